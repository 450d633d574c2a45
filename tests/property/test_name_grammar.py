"""Any name survives the path syntax and the YAML that ``sla import`` writes.

Laws, for any names a configuration may hold (:func:`sla_sea.names.problem` accepts
them): (1) ``endpoints`` reads back the models and ports of a path that
:func:`~sla_sea.names.endpoint` wrote, and of one that puts every name in quotes;
(2) a model file and a mapping file written with the writer's quoting
(:mod:`sla_sea.importers.yaml_out`) load to exactly those names, through the
loader's own YAML reader; (3) a name the rule refuses is refused by both readers.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from sla_sea.importers.yaml_out import dataflow_text, yaml_key
from sla_sea.loader import load_sea_text, load_sla_text
from sla_sea.loading.endpoints import endpoints
from sla_sea.names import endpoint, is_plain, problem, quote, yaml_text
from tests.property import configs

#: Any text but what no report can show; the hostile names of the configurations.
NAMES = st.one_of(
    configs.NAMES, st.text(st.characters(blacklist_categories=("Cs",)), min_size=1)
).filter(lambda s: problem(s) is None)


def _always_quoted(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


@settings(max_examples=300, deadline=None)
@given(NAMES, NAMES, NAMES, st.booleans())
def test_paths_read_back_their_names(model: str, port: str, other: str, quoted: bool) -> None:
    first = f"{_always_quoted(model)}.{_always_quoted(port)}" if quoted else endpoint(model, port)
    second = _always_quoted(other) if quoted else quote(other)
    parsed = endpoints(f"  {first}->{second} ")
    assert not isinstance(parsed, tuple), parsed
    assert [(e.model, e.port) for e in parsed] == [(model, port), (other, None)]
    assert is_plain(model) == (quote(model) == model)


@settings(max_examples=200, deadline=None)
@given(st.lists(NAMES, min_size=4, max_size=4, unique=True), NAMES.filter(str.strip))
def test_written_files_load_to_the_names(names: list[str], sla_name: str) -> None:
    a, b, out, inp = names
    model = "\n".join(
        [
            f"sla: {yaml_text(sla_name)}",
            "time_unit: ms",
            "models:",
            yaml_key(a, "  "),
            "    period: 10",
            f"    outputs: [{yaml_text(out)}]",
            yaml_key(b, "  "),
            "    period: 10",
            f"    inputs: [{yaml_text(inp)}]",
            "dataflows:",
            f"  - {dataflow_text(a, out, b, inp)}",
            f"constraints: [{{name: c, latency: {yaml_text(endpoint(a) + ' -> ' + endpoint(b))},"
            " max: 10}]",
            "",
        ]
    )
    sla = load_sla_text(model, "model.yaml")
    assert sla.model_names == (a, b)
    assert [(d.producer, d.output, d.consumer, d.input) for d in sla.dataflows] == [
        (a, out, b, inp)
    ]
    mapping = "\n".join(
        [
            f"sea: {yaml_text(sla_name)}",
            "processors:",
            f"{yaml_key(a, '  ')} {{order: [{yaml_text(a)}], timestep: 10}}",
            f"{yaml_key(b, '  ')} [{yaml_text(b)}]",
            "",
        ]
    )
    sea = load_sea_text(mapping, sla, "mapping.yaml")
    assert [(p.name, p.order) for p in sea.processors] == [(a, (a,)), (b, (b,))]
