"""Paths: ``A -> B -> C`` text (or a list of dataflows) resolved hop by hop on the graph."""

from __future__ import annotations

from sla_sea.loading.endpoints import (
    Endpoint,
    Graph,
    Locate,
    ModelInfo,
    _ep,
    endpoints,
    port_list,
    quoting_hint,
)
from sla_sea.loading.reporter import Reporter, names
from sla_sea.loading.suggest import closest, did_you_mean
from sla_sea.loading.yamlnodes import YNode, YScalar, YSeq, kind_name
from sla_sea.model import Dataflow, Path, path_name
from sla_sea.names import endpoint
from sla_sea.source import Span


class PathReader:
    """Resolves the string and list forms of a path against a :class:`Graph`."""

    def __init__(self, report: Reporter, graph: Graph) -> None:
        self.report = report
        self.graph = graph

    def node(self, node: YNode, *, simple: bool, what: str = "a path") -> Path | None:
        if isinstance(node, YScalar) and node.tag == "str":
            return self.text(node.text, node.sub_span, node.span, simple=simple)
        if isinstance(node, YSeq):
            return self.hops(node, simple=simple)
        self.report.error(
            "E104",
            f"{what} must be a string like `A -> B -> C` or a list of dataflows,"
            f" not {kind_name(node)}",
            node.span,
            "expected a path",
            help="write `A -> C`, or `[A.t -> B.a, B.x -> C.b]`",
        )
        return None

    def _model(self, name: str, span: Span) -> ModelInfo | None:
        info = self.graph.models.get(name)
        if info is None:
            hint = self.graph.suggest(name)
            self.report.error_once(
                ("E201", name),
                "E201",
                f"unknown model `{name}`",
                span,
                "no such model",
                help=hint or "declare it under `models`",
            )
        return info

    def _unread(self, infos: list[ModelInfo], what: str, span: Span) -> bool:
        """Whether a model's ports are unread; the path is then noted on that model's error."""
        for info in infos:
            if info.inputs is None or info.outputs is None:
                if info.cause is not None:
                    self.report.consequence(
                        info.cause, f"{what} at line {span.line} is not checked until then"
                    )
                return True
        return False

    def text(self, text: str, locate: Locate, whole: Span, *, simple: bool) -> Path | None:
        parsed = endpoints(text)
        if isinstance(parsed, tuple):
            start, end, problem = parsed
            self.report.error(
                "E207",
                f"invalid path `{text}`: {problem}",
                locate(start, end),
                "cannot read this step",
                help=quoting_hint(text[start:end], self.graph.models)
                or "write models joined by `->`, e.g. `A -> B -> C`, with `model.port`"
                " where a hop needs its ports",
            )
            return None
        if len(parsed) < 2:
            self.report.error(
                "E207",
                f"path `{text}` names a single model",
                whole,
                "one model",
                help=f"a path joins at least two models with `->`, e.g. `{text} -> C`"
                + (" (items of a list are separated by `,`)" if "," in text else ""),
            )
            return None
        infos: list[ModelInfo] = []
        for ep in parsed:
            info = self._model(ep.model, locate(ep.start, ep.end))
            if info is None:
                return None
            infos.append(info)
        if self._unread(infos, f"the path `{text}`", whole):
            return None  # a model with unreadable ports: its own error says why
        roles = self._roles(parsed, infos, locate)
        if roles is None:
            return None
        hops: list[Dataflow] = []
        for i in range(len(parsed) - 1):
            a, b = parsed[i], parsed[i + 1]
            out_port = a.port if roles[i] == "out" else None
            in_port = b.port if roles[i + 1] == "in" else None
            hop = self._hop(a, b, out_port, in_port, locate(a.start, b.end))
            if hop is None:
                return None
            hops.append(hop)
        # One dataflow is always a meaningful path, a self-loop included; only
        # longer walks round a loop are refused.
        if simple and len(hops) > 1 and not self._simple(parsed, locate):
            return None
        # Keep the user's spelling (normalised): it is the path's name in reports,
        # and its ports tell apart paths that differ only by a hop's dataflow.
        written = " -> ".join(endpoint(ep.model, ep.port) for ep in parsed)
        return Path(tuple(hops), span=whole, text=written)

    def _roles(
        self, parsed: list[Endpoint], infos: list[ModelInfo], locate: Locate
    ) -> list[str | None] | None:
        """Which hop each ``model.port`` token selects: ``in``, ``out`` or none."""
        roles: list[str | None] = []
        ok = True
        last = len(parsed) - 1
        for i, (ep, info) in enumerate(zip(parsed, infos, strict=True)):
            if ep.port is None:
                roles.append(None)
                continue
            assert info.inputs is not None and info.outputs is not None  # checked by the caller
            is_in, is_out = ep.port in info.inputs, ep.port in info.outputs
            span = locate(ep.start, ep.end)
            role: str | None = None
            if (i == 0 and is_out) or (i == last and is_in):
                role = "out" if i == 0 else "in"
            elif i == 0 and is_in:
                self.report.error(
                    "E204",
                    f"path starts at `{endpoint(ep.model, ep.port)}`, an input port",
                    span,
                    "input port",
                    help=f"name an output port of `{ep.model}`"
                    + port_list(" (outputs: ", info.outputs, ")"),
                )
            elif i == last and is_out:
                self.report.error(
                    "E204",
                    f"path ends at `{endpoint(ep.model, ep.port)}`, an output port",
                    span,
                    "output port",
                    help=f"name an input port of `{ep.model}`"
                    + port_list(" (inputs: ", info.inputs, ")"),
                )
            elif 0 < i < last and is_in and is_out:
                self.report.error(
                    "E207",
                    f"port `{ep.port}` of `{ep.model}` is both an input and an output",
                    span,
                    "ambiguous port",
                    help="give the path as a list of dataflows: `[A.t -> B.a, B.x -> C.b]`",
                )
            elif 0 < i < last and (is_in or is_out):
                role = "in" if is_in else "out"
            else:
                ports = [*info.inputs, *info.outputs]
                self.report.error(
                    "E202",
                    f"model `{ep.model}` has no port `{ep.port}`",
                    span,
                    "no such port",
                    help=did_you_mean(ep.port, ports)
                    or port_list(f"ports of `{ep.model}`: ", dict.fromkeys(ports), "")
                    or f"`{ep.model}` declares no ports",
                )
            if role is None:
                ok = False
            roles.append(role)
        return roles if ok else None

    def _hop(
        self, a: Endpoint, b: Endpoint, out_port: str | None, in_port: str | None, span: Span
    ) -> Dataflow | None:
        pair = (a.model, b.model)
        candidates = self.graph.between.get(pair, [])
        matching = [
            df
            for df in candidates
            if (out_port is None or df.output == out_port)
            and (in_port is None or df.input == in_port)
        ]
        if len(matching) == 1:
            return matching[0]
        hop_text = f"{_ep(a.model, out_port)} -> {_ep(b.model, in_port)}"
        if matching:
            first = matching[0]
            self.report.error(
                "E208",
                f"ambiguous hop `{hop_text}`: {len(matching)} dataflows",
                span,
                "which dataflow?",
                notes=[f"candidates: {names([df.label for df in matching])}"],
                help=f"write the hop with ports, e.g. `{first.label}`, or give the path as a"
                " list of dataflows",
            )
            return None
        broken = self.graph.broken_hop(a.model, b.model)
        if broken is not None:
            # The dataflow it needs failed to load: a consequence of that error.
            if broken.cause is not None:
                self.report.consequence(
                    broken.cause,
                    f"the hop `{hop_text}` at line {span.line} needs this dataflow",
                )
            return None
        if candidates:
            help_text = f"dataflows from `{a.model}` to `{b.model}`: " + names(
                [df.label for df in candidates]
            )
        else:
            feeds = list(dict.fromkeys(df.consumer for df in self.graph.out_of.get(a.model, [])))
            if feeds:
                near = closest(b.model, feeds)
                help_text = (
                    f"did you mean `{a.model} -> {near}`? " if near is not None else ""
                ) + f"`{a.model}` feeds {names(feeds)}"
            else:
                help_text = f"`{a.model}` feeds no model; declare the dataflow under `dataflows`"
        self.report.error(
            "E209",
            f"no dataflow from `{_ep(a.model, out_port)}` to `{_ep(b.model, in_port)}`",
            span,
            "no such hop",
            help=help_text,
        )
        return None

    def _simple(self, parsed: list[Endpoint], locate: Locate) -> bool:
        seen: set[str] = set()
        for ep in parsed:
            if ep.model in seen:
                self.report.error(
                    "E207",
                    f"path visits `{ep.model}` twice",
                    locate(ep.start, ep.end),
                    "visited again here",
                    help="a constraint's path visits each model at most once",
                )
                return False
            seen.add(ep.model)
        return True

    def hops(self, node: YSeq, *, simple: bool) -> Path | None:
        if not node.items:
            self.report.error(
                "E207",
                "path lists no dataflow",
                node.span,
                "empty path",
                help="list the dataflows in order, e.g. `[A.t -> B.a, B.x -> C.b]`",
            )
            return None
        hops: list[Dataflow] = []
        ok = True
        for item in node.items:
            df = self._listed_dataflow(item)
            if df is None:
                ok = False
                continue
            if ok and hops and hops[-1].consumer != df.producer:
                self.report.error(
                    "E207",
                    f"dataflow `{df.label}` does not continue the path, which reaches"
                    f" `{hops[-1].consumer}`",
                    item.span,
                    "broken chain",
                    help="each dataflow must start at the model where the previous one ends",
                )
                ok = False
            hops.append(df)
        if not ok:
            return None
        if simple and len(hops) > 1:
            seen = {hops[0].producer}
            for df, item in zip(hops, node.items, strict=True):
                if df.consumer in seen:
                    self.report.error(
                        "E207",
                        f"path visits `{df.consumer}` twice",
                        item.span,
                        "visited again here",
                        help="a constraint's path visits each model at most once",
                    )
                    return None
                seen.add(df.consumer)
        return Path(tuple(hops), span=node.span, text=self._name(hops))

    def _name(self, hops: list[Dataflow]) -> str:
        """The path's name in reports, which loads back as it (see :func:`path_name`)."""
        between = self.graph.between
        models = self.graph.models

        def both(model: str, port: str) -> bool:
            outputs = models[model].outputs if model in models else None
            return outputs is not None and port in outputs

        return path_name(hops, lambda d: len(between.get((d.producer, d.consumer), ())) > 1, both)

    def _listed_dataflow(self, item: YNode) -> Dataflow | None:
        if not (isinstance(item, YScalar) and item.tag == "str"):
            self.report.error(
                "E104",
                f"a hop of a path must be a dataflow string, not {kind_name(item)}",
                item.span,
                "expected a dataflow",
                help="write `producer.port -> consumer.port`",
            )
            return None
        parsed = endpoints(item.text)
        if (
            isinstance(parsed, tuple)
            or len(parsed) != 2
            or None in (parsed[0].port, parsed[1].port)
        ):
            self.report.error(
                "E207",
                f"`{item.text}` is not a dataflow",
                item.span,
                "expected `producer.port -> consumer.port`",
                help="each hop of a path given as a list is a dataflow `producer.port ->"
                " consumer.port`",
            )
            return None
        a, b = parsed
        label = f"{endpoint(a.model, a.port)} -> {endpoint(b.model, b.port)}"
        found = self.graph.by_label.get(label)
        if found is not None:
            return found
        infos: list[ModelInfo] = []
        for ep in (a, b):
            info = self._model(ep.model, item.sub_span(ep.start, ep.end))
            if info is None:
                return None
            infos.append(info)
        if self._unread(infos, f"the hop `{label}`", item.span):
            return None
        broken = self.graph.broken_hop(a.model, b.model)
        if broken is not None:
            if broken.cause is not None:
                self.report.consequence(
                    broken.cause, f"the hop `{label}` at line {item.span.line} needs this dataflow"
                )
            return None
        between = [df.label for df in self.graph.between.get((a.model, b.model), [])]
        hint = closest(label, between or [df.label for df in self.graph.out_of.get(a.model, [])])
        self.report.error(
            "E209",
            f"`{label}` is not a dataflow of the model",
            item.span,
            "no such dataflow",
            help=(f"did you mean `{hint}`?" if hint else "declare it under `dataflows`"),
        )
        return None
