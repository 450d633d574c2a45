"""Coincidence groups of the `constraints:` section: which paths each one compares.

A group gives its paths explicitly (`paths:`) or as every simple path from a
model (`from:`, optionally filtered by `inputs:`). Every malformed group is
E211, raised by one helper (:meth:`CoincidenceReader._group_error`).
"""

from __future__ import annotations

from collections.abc import Sequence

from sla_sea.diagnostics import Label
from sla_sea.loading.endpoints import ModelInfo, port_list
from sla_sea.loading.fields import EXAMPLES, Fields
from sla_sea.loading.paths import PathReader
from sla_sea.loading.sla_reader import SlaReader
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YNode
from sla_sea.model import (
    CoincidenceConstraint,
    Dataflow,
    Path,
)
from sla_sea.source import Span


class CoincidenceReader(SlaReader):
    """Reads one coincidence constraint's consumer, tolerance and paths."""

    def _coincidence(
        self,
        f: Fields,
        *,
        where: str,
        name: str,
        description: str | None,
        span: Span,
        paths: PathReader,
    ) -> CoincidenceConstraint | None:
        consumer_node = f.values["coincidence"]
        consumer = self.name(consumer_node, f"`coincidence` of {where} (the consumer)")
        info: ModelInfo | None = None
        if consumer is not None:
            info = self.infos.get(consumer)
            if info is None:
                self.report.error_once(
                    ("E201", consumer),
                    "E201",
                    f"unknown model `{consumer}`",
                    consumer_node.span,
                    "no such model",
                    help=self.graph.suggest(consumer) or "declare it under `models`",
                )
        tolerance = 0
        if "tolerance" in f:
            tolerance = (
                self.integer(
                    f.values["tolerance"],
                    f"`tolerance` of {where}",
                    "tolerance",
                    minimum=0,
                    time=True,
                )
                or 0
            )
        has_paths = "paths" in f
        if not self._which_paths(f, where):
            return None
        if consumer is None or info is None:
            return None
        if has_paths:
            found = self._group(f.values["paths"], where, consumer, paths)
            if found is None:
                return None
            return CoincidenceConstraint(
                name=name,
                consumer=consumer,
                paths=found,
                tolerance=tolerance,
                description=description,
                span=span,
            )
        source = self._source(f.values["from"], where, consumer)
        inputs, inputs_ok = self._group_inputs(f.get("inputs"), where, consumer, info)
        if source is None or not inputs_ok:
            return None
        return CoincidenceConstraint(
            name=name,
            consumer=consumer,
            source=source,
            inputs=inputs,
            tolerance=tolerance,
            description=description,
            span=span,
        )

    def _group(
        self, node: YNode, where: str, consumer: str, paths: PathReader
    ) -> tuple[Path, ...] | None:
        seq = self.sequence(node, f"`paths` of {where}", EXAMPLES["paths"])
        if seq is None:
            return None
        if len(seq.items) < 2:
            self._group_error(
                f"{where} needs at least 2 paths, got {len(seq.items)}",
                seq.span,
                "too few paths",
                help="list two or more paths ending at"
                f" `{consumer}`, e.g. `paths: [X -> {consumer}, Y -> {consumer}]`",
            )
            return None
        found: list[Path] = []
        seen: dict[tuple[Dataflow, ...], Span] = {}
        ok = True
        for item in seq.items:
            path = paths.node(item, simple=True)
            if path is None:
                ok = False
                continue
            if path.consumer != consumer:
                self._group_error(
                    f"path `{path.label}` ends at `{path.consumer}`, not at the consumer"
                    f" `{consumer}` of {where}",
                    item.span,
                    f"does not end at `{consumer}`",
                    help=f"every path of a coincidence group ends at `{consumer}`",
                )
                ok = False
                continue
            first = seen.get(path.hops)
            if first is not None:
                self._group_error(
                    f"path `{path.label}` is listed twice in {where}",
                    item.span,
                    "listed again here",
                    secondary=[Label(first, "first listed here")],
                    help="remove the second one",
                )
                ok = False
                continue
            seen[path.hops] = item.span
            found.append(path)
        return tuple(found) if ok else None

    def _source(self, node: YNode, where: str, consumer: str) -> str | None:
        source = self.name(node, f"`from` of {where}")
        if source is None:
            return None
        if source not in self.infos:
            self.report.error_once(
                ("E201", source),
                "E201",
                f"unknown model `{source}`",
                node.span,
                "no such model",
                help=self.graph.suggest(source) or "declare it under `models`",
            )
            return None
        if source == consumer:
            self._group_error(
                f"`from` of {where} is its consumer `{consumer}`",
                node.span,
                "source is the consumer",
                help="name the model where the paths start; they end at the consumer",
            )
            return None
        return source

    def _group_inputs(
        self, node: YNode | None, where: str, consumer: str, info: ModelInfo
    ) -> tuple[tuple[str, ...] | None, bool]:
        """The ``inputs`` filter (``None``: absent, every path kept), and whether it is valid."""
        if node is None:
            return None, True
        seq = self.sequence(node, f"`inputs` of {where}", "inputs: [a, b]")
        if seq is None:
            return None, False
        if not seq.items:
            self._group_error(
                f"`inputs` of {where} lists no input port",
                seq.span,
                "empty filter",
                help="list input ports of the consumer, or remove `inputs` to keep every path",
            )
            return None, False
        ok = True
        chosen: list[str] = []
        for item in seq.items:
            port = self.name(item, "port name")
            if port is None:
                ok = False
                continue
            if info.inputs is None or info.outputs is None:
                if info.cause is not None:
                    self.report.consequence(
                        info.cause, f"the `inputs` of {where} are not checked until then"
                    )
                ok = False
                break
            if port not in info.inputs:
                is_output = port in info.outputs
                self.report.error(
                    "E202",
                    f"`{port}` is an output port of `{consumer}`, not an input"
                    if is_output
                    else f"model `{consumer}` has no input port `{port}`",
                    item.span,
                    "not an input port",
                    help=did_you_mean(port, list(info.inputs))
                    or port_list(f"input ports of `{consumer}`: ", info.inputs, "")
                    or f"`{consumer}` declares no input ports",
                )
                ok = False
                continue
            chosen.append(port)
        return (tuple(chosen), True) if ok else (None, False)

    def _group_error(
        self,
        message: str,
        span: Span,
        label: str,
        *,
        help: str,
        secondary: Sequence[Label] = (),
    ) -> None:
        """E211: a coincidence group that does not say which paths it compares."""
        self.report.error("E211", message, span, label, secondary=secondary, help=help)

    def _which_paths(self, f: Fields, where: str) -> bool:
        """Whether a group gives its paths one way: `paths`, or `from` (with `inputs`)."""
        has_paths, has_from = "paths" in f, "from" in f
        if has_paths and has_from:
            self._group_error(
                f"{where} gives both `paths` and `from`",
                f.keys["from"].span,
                "second way to give the paths",
                secondary=[Label(f.keys["paths"].span, "`paths` given here")],
                help="keep `paths` (explicit) or `from` (every simple path from a model)",
            )
            return False
        if not has_paths and not has_from:
            self._group_error(
                f"coincidence {where} gives neither `paths` nor `from`",
                f.keys["coincidence"].span,
                "which paths?",
                help="add `paths: [A -> C, B -> C]`, or `from: S` for every path from `S`",
            )
            return False
        if "inputs" in f and not has_from:
            self._group_error(
                f"`inputs` of {where} needs `from`",
                f.keys["inputs"].span,
                "only with `from`",
                help="`inputs` limits the paths found with `from`; with `paths`, list only the"
                " paths you mean",
            )
            return False
        return True
