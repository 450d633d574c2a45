"""The allocation options file (``allocation.yaml``): its YAML tree -> ``AllocationOptions``.

It is read exactly as the model and mapping files are: the same bounded read
and YAML tree (spans, node/depth/size limits, duplicate keys refused), the same
typed field readers (a YAML 1.1 ``yes`` or ``on`` where a name or a number is
expected is an error that says so), did-you-mean for unknown keys, and every
problem in one :class:`~sla_sea.diagnostics.LoadError`. The options themselves
(their defaults, and the checks of the keyword-argument path) belong to the
allocator (``allocator/config.py``); this module only reads them. A file that
holds only comments means the defaults.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Collection
from typing import Any, Final

from sla_sea.allocator.config import (
    CONFIG_KEYS,
    OBJECTIVES,
    PARTITIONER_NAMES,
    SDP_MODES,
    SOLVER_NAMES,
    TIMESTEP_RULES,
    AllocationOptions,
)
from sla_sea.diagnostics import Label, LoadError
from sla_sea.loading.fields import Reader
from sla_sea.loading.files import LoadLimits, is_blank, parse_root, read_file
from sla_sea.loading.reporter import Reporter, code, point
from sla_sea.loading.suggest import Suggester
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar, YSeq, kind_name
from sla_sea.model import EXCHANGES
from sla_sea.source import Span

_WHERE: Final = "the options file"
#: How each key is written, for the hints of "wrong type" errors.
_EXAMPLES: Final = {
    "processors": "processors: 3",
    "load_bound": "load_bound: 0.5",
    "time_limit": "time_limit: 30",
    "mip_gap": "mip_gap: 0.0001",
    "pinned": "pinned: {engine: hil}",
    "together": "together: [[a, b]]",
    "apart": "apart: [[a, b]]",
    "timesteps": "timesteps: {hil: 5}",
}
_CHOICES: Final = {
    "objective": OBJECTIVES,
    "timestep_rule": TIMESTEP_RULES,
    "solver": SOLVER_NAMES,
    "partitioner": PARTITIONER_NAMES,
    "sdp_bound": SDP_MODES,
    "exchange": EXCHANGES,
}
#: Quoted words that mean a boolean (`'yes'` is a string, `yes` is true in YAML 1.1).
_TRUE_FALSE: Final = {
    **dict.fromkeys(("true", "yes", "on"), "true"),
    **dict.fromkeys(("false", "no", "off"), "false"),
}
_PROCESSORS_HELP: Final = "write `processors: 3`, or name them: `processors: [lp1, hil]`"
#: Keys of the model and mapping files: the likely mistake is the file, not the key.
_OTHER_FILE: Final = dict.fromkeys(
    ("sla", "models", "time_unit", "dataflows", "constraints"),
    "this looks like a model or mapping file; `--config` takes the allocation options"
    " (`processors:`, `objective:`, `pinned:`...)",
)


class OptionsReader(Reader):
    """Reads the options file's root mapping into ``AllocationOptions`` keyword arguments."""

    def __init__(self, report: Reporter, models: Collection[str] | None = None) -> None:
        # Timesteps are in the model's time unit, which this file does not know.
        super().__init__(report, None)
        # The SLA's models, when it loaded: a name it lacks is located here.
        self.models = models
        self.suggester = Suggester(models or ())

    def _model(self, node: YNode, what: str) -> str | None:
        """A model name; with the SLA known, one of its models."""
        name = self.string(node, what)
        if name is None or self.models is None or name in self.models:
            return name
        self.report.error(
            "E201",
            f"unknown model `{name}` in {what.removeprefix('model name in ')}",
            node.span,
            "no such model",
            help=self.suggester.did_you_mean(name)
            or f"the SLA's models are {', '.join(f'`{m}`' for m in sorted(self.models))}",
        )
        return None

    def load(self, root: YMap) -> dict[str, Any]:
        """The valid options, by key (complete only if nothing was reported)."""
        fields = self.fields(root, CONFIG_KEYS, _WHERE, point(root.span), unknown_help=_OTHER_FILE)
        values: dict[str, Any] = {}
        for key, node in fields.values.items():
            value = _READERS[key](self, key, node)
            if value is not None:
                values[key] = value
        return values

    # -- scalars ------------------------------------------------------------

    def _choice(self, key: str, node: YNode) -> str | None:
        if key == "sdp_bound" and isinstance(node, YScalar) and node.tag == "bool":
            # `sdp_bound: off` is YAML 1.1's false: the word written is the mode meant.
            word = node.text.lower()
            if word in SDP_MODES:
                return word
        return self.choice(node, f"`{key}`", _CHOICES[key])

    def _name(self, key: str, node: YNode) -> str | None:
        return self.string(node, "`sea` (the generated mapping's name)")

    def _boolean(self, key: str, node: YNode) -> bool | None:
        # YAML 1.1 reads `yes` and `on` as true: where a boolean is expected, that is meant.
        if isinstance(node, YScalar) and node.tag == "bool":
            return bool(node.value)
        help_text = f"write `{key}: true` or `{key}: false`"
        word = node.text.lower() if isinstance(node, YScalar) else ""
        if word in _TRUE_FALSE:
            help_text = f"write `{key}: {_TRUE_FALSE[word]}`, without quotes"
        self.report.error(
            "E104",
            f"`{key}` must be true or false, not {kind_name(node)}",
            node.span,
            "expected true or false",
            help=help_text,
        )
        return None

    def _positive(self, key: str, node: YNode) -> float | None:
        """A finite number > 0 (int or float, never a boolean)."""
        example = code(_EXAMPLES[key])
        if isinstance(node, YScalar) and node.tag in ("int", "float"):
            assert isinstance(node.value, int | float)  # for mypy: the tag fixes the type
            try:
                value = float(node.value)
            except OverflowError:  # an integer beyond the float range
                value = math.inf
            if math.isfinite(value) and value > 0:
                return value
            self.report.error(
                "E106",
                f"`{key}` must be a positive finite number, got `{node.text}`",
                node.span,
                "out of range",
                help=f"write {example} with a value > 0",
            )
            return None
        help_text = f"write {example}"
        if isinstance(node, YScalar) and node.tag == "str" and not node.plain:
            help_text = f"remove the quotes: `{key}: {node.text}`"
        self.report.error(
            "E104",
            f"`{key}` must be a number, not {kind_name(node)}",
            node.span,
            "expected a number",
            help=help_text,
        )
        return None

    # -- processors ---------------------------------------------------------

    def _processors(self, key: str, node: YNode) -> int | tuple[str, ...] | None:
        """A count, or a list of distinct names."""
        if isinstance(node, YScalar) and node.tag in ("int", "float"):
            return self.integer(
                node, "`processors`", key, minimum=1, time=False, example=_EXAMPLES[key]
            )
        if not isinstance(node, YSeq):
            self.report.error(
                "E104",
                "`processors` must be a number of processors or a list of their names,"
                f" not {kind_name(node)}",
                node.span,
                "expected a count or a list",
                help=_PROCESSORS_HELP,
            )
            return None
        if not node.items:
            self.report.error(
                "E106",
                "`processors` lists no processor",
                node.span,
                "empty list",
                help=_PROCESSORS_HELP,
            )
            return None
        seen: dict[str, Span] = {}
        for item in node.items:
            name = self.string(item, "processor name in `processors`")
            if name is None:
                continue
            if name in seen:
                self.report.error(
                    "E114",
                    f"two processors are named `{name}`",
                    item.span,
                    "second one",
                    secondary=[Label(seen[name], "first one")],
                    help="give every processor its own name",
                )
            seen.setdefault(name, item.span)
        return tuple(seen)

    # -- mappings and groups of names ---------------------------------------

    def _pinned(self, key: str, node: YNode) -> dict[str, str] | None:
        body = self.mapping(node, "`pinned`", _EXAMPLES[key])
        if body is None:
            return None
        out: dict[str, str] = {}
        for k, v in body.entries:
            model = self._model(k, "model name in `pinned`")
            where = f"processor of `{model}` in `pinned`" if model else "processor in `pinned`"
            processor = self.string(v, where)
            if model is not None and processor is not None:
                out[model] = processor
        return out

    def _timesteps(self, key: str, node: YNode) -> dict[str, int] | None:
        body = self.mapping(node, "`timesteps`", _EXAMPLES[key])
        if body is None:
            return None
        out: dict[str, int] = {}
        for k, v in body.entries:
            processor = self.string(k, "processor name in `timesteps`")
            if processor is None:
                continue
            what = f"timestep of `{processor}` in `timesteps`"
            timestep = self.integer(
                v, what, processor, minimum=1, time=True, example=f"{processor}: 10"
            )
            if timestep is not None:
                out[processor] = timestep
        return out

    def _groups(self, key: str, node: YNode) -> tuple[tuple[str, ...], ...] | None:
        """A list of groups, each a list of at least two different model names."""
        example = _EXAMPLES[key]
        body = self.sequence(node, f"`{key}`", example)
        if body is None:
            return None
        if body.items and all(isinstance(item, YScalar) for item in body.items):
            # `together: [a, b]`: one group written without its own brackets.
            texts = ", ".join(item.text for item in body.items if isinstance(item, YScalar))
            self.report.error(
                "E104",
                f"`{key}` must be a list of groups (lists of model names), not a list of names",
                body.span,
                "expected a list of lists",
                help=f"write one group as `{key}: [[{texts}]]`",
            )
            return None
        groups: list[tuple[str, ...]] = []
        for i, item in enumerate(body.items, start=1):
            what = f"group {i} of `{key}`"
            group = self.sequence(item, what, example)
            if group is None:
                continue
            names = [self._model(m, f"model name in {what}") for m in group.items]
            valid = tuple(n for n in names if n is not None)
            if len(valid) == len(names) and len(set(valid)) < 2:
                self.report.error(
                    "E106",
                    f"{what} must name at least two different models",
                    group.span,
                    "fewer than two models",
                    help="a group relates models to each other: add a model, or remove the group",
                )
            groups.append(valid)
        return tuple(groups)


#: The reader of each key (``CONFIG_KEYS`` lists them all).
_READERS: Final[dict[str, Callable[[OptionsReader, str, YNode], Any]]] = {
    **dict.fromkeys(_CHOICES, OptionsReader._choice),
    **dict.fromkeys(("exact", "phases"), OptionsReader._boolean),
    **dict.fromkeys(("load_bound", "time_limit", "mip_gap"), OptionsReader._positive),
    "sea": OptionsReader._name,
    "processors": OptionsReader._processors,
    "pinned": OptionsReader._pinned,
    "timesteps": OptionsReader._timesteps,
    "together": OptionsReader._groups,
    "apart": OptionsReader._groups,
}


def load_options_text(
    text: str,
    file: str = "<options>",
    *,
    limits: LoadLimits = LoadLimits(),
    models: Collection[str] | None = None,
) -> AllocationOptions:
    """Read allocation options from ``text`` (spans name ``file``); no document: the defaults.

    ``models``: the SLA's model names, when the SLA is known; a pinned or
    grouped model outside them is then a located E201 with a did-you-mean.

    Raises:
        LoadError: listing every problem found in the text.
    """
    root, report = parse_root(text, file, limits)
    if root is None or is_blank(root):
        if report.diagnostics:
            raise LoadError(report.diagnostics)
        return AllocationOptions()
    if not isinstance(root, YMap):
        report.error(
            "E104",
            f"{_WHERE} must be a mapping of option: value, not {kind_name(root)}",
            root.span,
            "expected a mapping",
            help="start from `processors: 3`",
        )
        raise LoadError(report.diagnostics)
    values = OptionsReader(report, models).load(root)
    if report.diagnostics:
        raise LoadError(report.diagnostics)
    return AllocationOptions(**values)


def load_options(
    path: str | os.PathLike[str], *, limits: LoadLimits = LoadLimits()
) -> AllocationOptions:
    """Read the allocation options file at ``path`` (named in spans exactly as given).

    Raises:
        LoadError: the file cannot be read, or lists every problem found in it.
    """
    file, text = read_file(path, limits)
    return load_options_text(text, file, limits=limits)
