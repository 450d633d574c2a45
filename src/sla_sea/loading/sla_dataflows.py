"""The `dataflows:` section of a model file: `A.out -> B.in`, endpoints checked."""

from __future__ import annotations

import re

from sla_sea.diagnostics import Label
from sla_sea.loading.endpoints import (
    DATAFLOW_RE,
    Endpoint,
    endpoints,
    quoting_hint,
)
from sla_sea.loading.fields import EXAMPLES
from sla_sea.loading.reporter import names
from sla_sea.loading.sla_reader import SlaReader
from sla_sea.loading.suggest import did_you_mean
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar, kind_name
from sla_sea.model import (
    Dataflow,
)
from sla_sea.names import endpoint


class DataflowsReader(SlaReader):
    """Reads `dataflows:` into ``self.dataflows`` and the path graph."""

    # -- dataflows ----------------------------------------------------------

    def _dataflows(self, node: YNode) -> None:
        seq = self.sequence(node, "`dataflows`", EXAMPLES["dataflows"])
        if seq is None:
            return
        for item in seq.items:
            self._dataflow(item)

    def _dataflow(self, item: YNode) -> None:
        form = "write `producer.port -> consumer.port`"
        if not (isinstance(item, YScalar) and item.tag == "str"):
            self.report.error(
                "E104",
                f"a dataflow must be a string, not {kind_name(item)}",
                item.span,
                "expected a dataflow",
                help=form
                + (" (a `: ` inside an item makes it a mapping)" if isinstance(item, YMap) else ""),
            )
            return
        fast = DATAFLOW_RE.match(item.text)
        if fast is not None and self._fast_dataflow(fast, item):
            return
        parsed = endpoints(item.text)
        if isinstance(parsed, tuple) or len(parsed) != 2:
            span = item.sub_span(parsed[0], parsed[1]) if isinstance(parsed, tuple) else item.span
            hint = (
                quoting_hint(item.text[parsed[0] : parsed[1]], self.infos)
                if isinstance(parsed, tuple)
                else None
            )
            self.report.error(
                "E203",
                f"`{item.text}` is not a dataflow",
                span,
                "expected `producer.port -> consumer.port`",
                help=hint or form,
            )
            return
        producer, consumer = parsed
        for ep in (producer, consumer):
            if ep.port is None:
                info = self.infos.get(ep.model)
                ports = (
                    (info.outputs if ep is producer else info.inputs) if info is not None else None
                )
                direction = "output" if ep is producer else "input"
                suggestion = (
                    f"; e.g. `{endpoint(ep.model, next(iter(ports)))}`"
                    if ports and len(ports) == 1
                    else ""
                )
                missing = self.report.error(
                    "E203",
                    f"`{ep.model}` in dataflow `{item.text}` names no port",
                    item.sub_span(ep.start, ep.end),
                    "port missing",
                    help=f"name the {direction} port: `{endpoint(ep.model)}.port`{suggestion}",
                )
                self.graph.break_dataflow(producer.model, consumer.model, missing)
                return
        cause = self._endpoint(producer, item, produce=True)
        other = self._endpoint(consumer, item, produce=False)
        cause = other if cause is None else cause
        if cause is not None:
            self.graph.break_dataflow(producer.model, consumer.model, cause)
            return
        if not self._known(producer, consumer):
            return
        assert producer.port is not None and consumer.port is not None  # checked above
        df = Dataflow(producer.model, producer.port, consumer.model, consumer.port, item.span)
        self._add_dataflow(df, item)

    def _fast_dataflow(self, match: re.Match[str], item: YScalar) -> bool:
        """Adds a well-formed dataflow whose names all resolve; ``False`` to diagnose it."""
        producer, output, consumer, input_ = match[2], match[3], match[5], match[6]
        p, c = self.infos.get(producer), self.infos.get(consumer)
        if (
            p is None
            or c is None
            or p.outputs is None
            or c.inputs is None
            or output not in p.outputs
            or input_ not in c.inputs
        ):
            return False
        self._add_dataflow(Dataflow(producer, output, consumer, input_, item.span), item)
        return True

    def _add_dataflow(self, df: Dataflow, item: YScalar) -> None:
        first = self.fed.get((df.consumer, df.input))
        if first is not None:
            same = first.label == df.label
            self.report.error(
                "E206",
                f"dataflow `{df.label}` is declared twice"
                if same
                else f"input `{endpoint(df.consumer, df.input)}` is fed by two dataflows",
                item.span,
                "declared again here" if same else "second dataflow",
                secondary=[Label(first.span or item.span, "first declared here")],
                help="remove one of them"
                if same
                else "an input port is fed by at most one dataflow; give the consumer another"
                " input port",
            )
            return
        self.fed[(df.consumer, df.input)] = df
        self.dataflows.append(df)
        self.graph.add(df)

    def _known(self, producer: Endpoint, consumer: Endpoint) -> bool:
        """Whether both ends' ports could be read; if not, the dataflow is noted on that error."""
        for ep in (producer, consumer):
            info = self.infos[ep.model]
            if info.inputs is None or info.outputs is None:
                if info.cause is not None:
                    self.report.consequence(
                        info.cause,
                        f"the dataflow `{endpoint(producer.model, producer.port)} -> "
                        f"{endpoint(consumer.model, consumer.port)}` is not checked until then",
                    )
                self.graph.break_dataflow(producer.model, consumer.model, info.cause)
                return False
        return True

    def _endpoint(self, ep: Endpoint, item: YScalar, *, produce: bool) -> int | None:
        """The index of the error on this end of a dataflow, or None when it resolves.

        An end on a model whose ports could not be read resolves here:
        :meth:`_known` notes the dataflow on that model's error.
        """
        span = item.sub_span(ep.start, ep.end)
        info = self.infos.get(ep.model)
        if info is None:
            hint = self.graph.suggest(ep.model)
            return self.report.error_once(
                ("E201", ep.model),
                "E201",
                f"unknown model `{ep.model}` in dataflow `{item.text}`",
                span,
                "no such model",
                help=hint or "declare it under `models`",
            )
        if info.inputs is None or info.outputs is None:
            return None  # its ports could not be read; that error is reported
        assert ep.port is not None  # the caller checked
        wanted, other = (info.outputs, info.inputs) if produce else (info.inputs, info.outputs)
        if ep.port in wanted:
            return None
        if ep.port in other:
            return self.report.error(
                "E204",
                f"dataflow {'starts at' if produce else 'ends at'} `{endpoint(ep.model, ep.port)}`,"
                f" an {'input' if produce else 'output'} port",
                span,
                f"{'input' if produce else 'output'} port",
                secondary=[Label(other[ep.port], "declared here")],
                help="a dataflow goes from an output port to an input port:"
                " `producer.output -> consumer.input`",
            )
        direction = "output" if produce else "input"
        return self.report.error(
            "E202",
            f"model `{ep.model}` has no {direction} port `{ep.port}`",
            span,
            "no such port",
            help=did_you_mean(ep.port, list(wanted))
            or (
                f"{direction} ports of `{ep.model}`: {names(list(wanted))}"
                if wanted
                else f"declare it: `{direction}s: [{ep.port}]` in `{ep.model}`"
            ),
        )

    # -- constraints --------------------------------------------------------
