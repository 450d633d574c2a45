"""Typed field access shared by both files: keys, strings, names and numbers."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Final

from sla_sea.loading.reporter import Reporter, code, names
from sla_sea.loading.suggest import closest, did_you_mean
from sla_sea.loading.yamlnodes import YMap, YNode, YScalar, YSeq, kind_name
from sla_sea.model import TIME_UNITS
from sla_sea.names import problem
from sla_sea.source import Span

_NAME_HELP: Final = (
    "a name is any text without line breaks or control characters; in a path, a name"
    " that is not an identifier is written in double quotes"
)
#: How each key is written, for "missing" and "wrong type" hints.
EXAMPLES: Final = {
    "sla": "sla: my_simulation",
    "sea": "sea: my_mapping",
    "time_unit": "time_unit: ms",
    "models": "models: {A: {period: 10, outputs: [t]}}",
    "processors": "processors: {lp1: [A, B]}",
    "period": "period: 10",
    "offset": "offset: 0",
    "timestep": "timestep: 10",
    "phase": "phase: 0",
    "min": "min: 0",
    "max": "max: 10",
    "tolerance": "tolerance: 0",
    "cost": "cost: 1.5",
    "order": "order: [A, B]",
    "inputs": "inputs: [a, b]",
    "outputs": "outputs: [t]",
    "dataflows": "dataflows: [A.t -> C.a]",
    "constraints": "constraints: [{latency: A -> C, max: 10}]",
    "paths": "paths: [A -> C, B -> C]",
    "initial": "initial: {t: 0}",
}
#: Largest time value: HLA's 64-bit logical time. Also keeps every figure of a
#: report printable (Python refuses int->str beyond 4300 digits).
_MAX_TIME: Final = 2**63 - 1


class Fields:
    """The known keys of one mapping, after unknown and missing keys are reported."""

    __slots__ = ("keys", "values")

    def __init__(self) -> None:
        self.keys: dict[str, YScalar] = {}
        self.values: dict[str, YNode] = {}

    def get(self, key: str) -> YNode | None:
        return self.values.get(key)

    def __contains__(self, key: str) -> bool:
        return key in self.values


class Reader:
    """Field readers that report wrong types and ranges in the contract's words."""

    def __init__(self, report: Reporter, time_unit: str | None) -> None:
        self.report = report
        self.unit = time_unit

    # -- mappings -----------------------------------------------------------

    def fields(
        self,
        node: YMap,
        allowed: Sequence[str],
        where: str,
        anchor: Span,
        *,
        required: Sequence[str] = (),
        unknown_help: Mapping[str, str] | None = None,
    ) -> Fields:
        out = Fields()
        unknown: list[YScalar] = []
        for key, value in node.entries:
            if not isinstance(key, YScalar):
                self.report.error(
                    "E103",
                    f"{where} has a complex key",
                    key.span,
                    "not a plain key",
                    help=f"keys of {where} are: {names(allowed, 20)}",
                )
                continue
            if key.text in allowed and key.tag == "str":
                out.keys[key.text] = key
                out.values[key.text] = value
                continue
            unknown.append(key)
        # A required key that a misspelt key stands for is not reported missing:
        # the misspelling is the cause, and its "did you mean" the fix.
        meant: set[str] = set()
        for key in unknown:
            special = (unknown_help or {}).get(key.text)
            near = closest(key.text, allowed)
            missing = (
                special is None and near is not None and near in required and near not in out.values
            )
            if missing and near is not None:
                meant.add(near)
            self.report.error(
                "E103",
                f"unknown key `{key.text}` in {where}",
                key.span,
                "unknown key",
                help=special
                or (f"did you mean `{near}`?" if near else None)
                or f"{where} accepts: {names(allowed, 20)}",
                notes=[f"{where} is missing `{near}`, which is required"] if missing else [],
            )
        for name in required:
            if name not in out.values and name not in meant:
                example = EXAMPLES.get(name)
                self.report.error(
                    "E105",
                    f"{where} is missing `{name}`",
                    anchor,
                    f"`{name}` is required",
                    help=f"add {code(example)}" if example else f"add `{name}`",
                )
        return out

    def mapping(self, node: YNode, what: str, example: str | None = None) -> YMap | None:
        if isinstance(node, YMap):
            return node
        self.report.error(
            "E104",
            f"{what} must be a mapping, not {kind_name(node)}",
            node.span,
            "expected a mapping",
            help=f"write it as {code(example)}" if example else None,
        )
        return None

    def sequence(self, node: YNode, what: str, example: str | None = None) -> YSeq | None:
        if isinstance(node, YSeq):
            return node
        self.report.error(
            "E104",
            f"{what} must be a list, not {kind_name(node)}",
            node.span,
            "expected a list",
            help=f"write it as {code(example)}" if example else None,
        )
        return None

    # -- strings and names --------------------------------------------------

    def string(self, node: YNode, what: str) -> str | None:
        if isinstance(node, YScalar) and node.tag == "str":
            if node.text.strip():
                return node.text
            self.report.error(
                "E106", f"{what} is empty", node.span, "empty", help=f"give {what} a value"
            )
            return None
        help_text = None
        if isinstance(node, YScalar) and node.tag != "null":
            help_text = f"quote it to make it a string: `'{node.text}'`"
        self.report.error(
            "E104",
            f"{what} must be a string, not {kind_name(node)}",
            node.span,
            "expected a string",
            help=help_text,
        )
        return None

    def name(self, node: YNode, what: str) -> str | None:
        """A model or port name: any string :func:`sla_sea.names.problem` accepts.

        Names keep any spelling (``Sub.C``, ``thrust[1]``, ``DP Controller``), as a
        configuration may. Refused: a scalar YAML reads as another type (``on``,
        ``null``, ``12``: quoting it makes it a name), and empty names or names with
        line breaks or control characters, which no report can show.
        """
        if isinstance(node, YScalar) and node.tag == "str":
            why = problem(node.text)
            if why is None:
                return node.text
            self.report.error(
                "E113",
                f"{what} {why}",
                node.span,
                "invalid name",
                help=_NAME_HELP,
            )
            return None
        if isinstance(node, YScalar) and node.tag in ("bool", "null", "int", "float"):
            if not node.text:
                self.report.error(
                    "E113", f"{what} is empty", node.span, "invalid name", help=_NAME_HELP
                )
                return None
            self.report.error(
                "E104",
                f"{what} `{node.text}` is read as {kind_name(node)} by YAML",
                node.span,
                "not a string",
                help=f"quote the name: `'{node.text}'`",
            )
            return None
        self.report.error(
            "E104",
            f"{what} must be a name, not {kind_name(node)}",
            node.span,
            "expected a name",
            help=_NAME_HELP,
        )
        return None

    def choice(self, node: YNode, what: str, choices: Sequence[str]) -> str | None:
        text = self.string(node, what)
        if text is None:
            return None
        if text in choices:
            return text
        hint = did_you_mean(text, choices)
        self.report.error(
            "E106",
            f"{what} must be one of {names(choices)}, not `{text}`",
            node.span,
            "unknown value",
            help=hint or f"use one of {names(choices)}",
        )
        return None

    # -- numbers ------------------------------------------------------------

    def integer(
        self, node: YNode, what: str, key: str, *, minimum: int, time: bool, example: str = ""
    ) -> int | None:
        """An integer ``>= minimum``; ``time`` values get hints about the time unit.

        ``example`` (how the key is written) defaults to the model files' :data:`EXAMPLES`.
        """
        unit = f"`{self.unit}`" if self.unit else "the time unit"
        example = code(example or EXAMPLES.get(key, f"{key}: 10"))
        kind = f"an integer number of {unit}" if time else "an integer"
        if isinstance(node, YScalar) and node.tag == "int":
            value = node.value
            assert isinstance(value, int)  # the int tag always constructs an int; for mypy
            oddity = _yaml11_int_oddity(node.text, value)
            if oddity is not None:
                message, help_text = oddity
                self.report.error("E104", message, node.span, "ambiguous number", help=help_text)
                return None
            if value < minimum:
                bound = "positive" if minimum == 1 else f"at least {minimum}"
                self.report.error(
                    "E106",
                    f"{what} must be {bound}, got {value}",
                    node.span,
                    "out of range",
                    help=f"write {example} with a value {'> 0' if minimum == 1 else '>= 0'}",
                )
                return None
            if time and value > _MAX_TIME:
                self.report.error(
                    "E106",
                    f"{what} must be at most 2**63 - 1 ticks (64-bit logical time),"
                    f" got a {len(node.text)}-digit number",
                    node.span,
                    "out of range",
                    help="use a coarser time_unit, or check the value",
                )
                return None
            return value
        label = "expected an integer"
        if isinstance(node, YScalar) and node.tag == "float":
            value_f = node.value
            assert isinstance(value_f, float)  # the float tag always constructs a float
            help_text = self._float_help(value_f, key) if time else "write a whole number"
            self.report.error(
                "E104",
                f"{what} must be {kind}, got `{node.text}`",
                node.span,
                label,
                help=help_text,
            )
            return None
        help_text = f"write {example}"
        if isinstance(node, YScalar) and node.tag == "str":
            as_number = _number_in_text(node.text)
            if as_number is not None and not node.plain:
                help_text = f"remove the quotes: `{key}: {node.text}`"
            elif as_number is not None and float(as_number).is_integer():
                help_text = (
                    f"`{node.text}` is a string in YAML 1.1, which reads exponents only after a"
                    f" dot; write {int(as_number)}"
                )
        self.report.error(
            "E104",
            f"{what} must be {kind}, not {kind_name(node)}",
            node.span,
            label,
            help=help_text,
        )
        return None

    def _float_help(self, value: float, key: str) -> str:
        unit = self.unit
        if unit is None:
            return "times are integers in the model's time unit; write a whole number"
        if math.isfinite(value) and value.is_integer():
            return f"times are integers in the time unit `{unit}`; write {key}: {int(value)}"
        if unit in TIME_UNITS and math.isfinite(value):
            finer = TIME_UNITS[TIME_UNITS.index(unit) + 1 :]
            for i, name in enumerate(finer, start=1):
                scaled = value * 1000**i
                if abs(scaled - round(scaled)) < 1e-6 * max(1.0, abs(scaled)):
                    return (
                        f"times are integers in the time unit `{unit}`; use a finer time_unit:"
                        f" {value:g} {unit} is {round(scaled)} {name}"
                    )
        return f"times are integers in the time unit `{unit}`; round it or use a finer time_unit"

    def number(self, node: YNode, what: str, key: str) -> float | None:
        """A finite number ``>= 0`` (int or float, never a boolean)."""
        if isinstance(node, YScalar) and node.tag in ("int", "float"):
            value = node.value
            assert isinstance(value, int | float)  # for mypy: the tag fixes the type
            try:
                value = float(value)
            except OverflowError:  # an integer beyond the float range, e.g. 400 digits
                value = math.inf
            if not math.isfinite(value) or value < 0:
                self.report.error(
                    "E106",
                    f"{what} must be a finite number >= 0, got `{node.text}`",
                    node.span,
                    "out of range",
                    help=f"write {code(EXAMPLES.get(key, key + ': 1'))}",
                )
                return None
            return value
        self.report.error(
            "E104",
            f"{what} must be a number, not {kind_name(node)}",
            node.span,
            "expected a number",
            help=f"write {code(EXAMPLES.get(key, key + ': 1'))}",
        )
        return None


def _yaml11_int_oddity(text: str, value: int) -> tuple[str, str] | None:
    """A message and a help for integers YAML 1.1 reads surprisingly (``010``, ``1:30``)."""
    body = text.lstrip("+-").replace("_", "")
    if ":" in body:
        return (
            f"`{text}` is read as the base-60 number {value} by YAML 1.1",
            f"write {value}, or quote the value if it is not a number",
        )
    if len(body) > 1 and body[0] == "0" and body[1] not in "xXbB" and body.strip("0"):
        return (
            f"`{text}` is read as the octal number {value} by YAML 1.1",
            f"write {value}, or {int(body)} without the leading zero",
        )
    return None


def _number_in_text(text: str) -> float | None:
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        return None
    return value if math.isfinite(value) else None
