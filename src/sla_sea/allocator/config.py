"""Allocation options, from keyword arguments or an options file (``allocation.yaml``).

The file lets an engineer keep the requirements of repeated allocations (pinned
hardware-in-the-loop models, load bounds, fixed timesteps) next to the model
file. Its format is documented in ``docs/allocation.md``; every problem in it is
reported at once, with the key that is wrong.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path as FsPath
from typing import Any, Literal

import yaml

Objective = Literal["traffic", "balance", "processors"]
TimestepRule = Literal["gcd", "free"]

OBJECTIVES: tuple[str, ...] = ("traffic", "balance", "processors")
TIMESTEP_RULES: tuple[str, ...] = ("gcd", "free")
#: ``none``: only the partitioner's repaired incumbent, no exact search.
SOLVER_NAMES: tuple[str, ...] = ("highs", "scip", "cpsat", "none")
#: ``auto``: KaHIP, then METIS if KaHIP finds nothing; ``none``: no incumbent.
PARTITIONER_NAMES: tuple[str, ...] = ("auto", "kahip", "metis", "none")
#: The semidefinite traffic bound: ``auto`` when it fits the budget, always, never.
SDP_MODES: tuple[str, ...] = ("auto", "on", "off")

#: Keys of the options file, in documentation order.
CONFIG_KEYS: tuple[str, ...] = (
    "processors",
    "exact",
    "objective",
    "load_bound",
    "pinned",
    "together",
    "apart",
    "timesteps",
    "timestep_rule",
    "phases",
    "time_limit",
    "mip_gap",
    "sea",
    "solver",
    "partitioner",
    "sdp_bound",
)


class ConfigError(Exception):
    """The options file (or the options) are invalid; ``problems`` lists every one."""

    def __init__(self, file: str, problems: tuple[str, ...]) -> None:
        self.file = file
        self.problems = problems
        super().__init__("\n".join(f"{file}: {p}" for p in problems))


@dataclass(frozen=True, slots=True)
class AllocationOptions:
    """What the allocator must honour and what it optimises (``docs/allocation.md``).

    ``processors`` is a count (names ``lp1..lpN``) or the processor names.
    """

    processors: int | tuple[str, ...] = 1
    exact: bool = False
    #: Default ``balance``: the least maximum load, then the least traffic among those.
    objective: Objective = "balance"
    #: Upper bound on each processor's load, sum of ``cost / period`` of its models.
    load_bound: float | None = None
    #: Model -> processor it must run on (e.g. hardware in the loop).
    pinned: Mapping[str, str] = field(default_factory=dict)
    #: Groups of models that must share a processor.
    together: tuple[tuple[str, ...], ...] = ()
    #: Groups of models that must be on pairwise different processors.
    apart: tuple[tuple[str, ...], ...] = ()
    #: Processor -> fixed timestep (written explicitly in the mapping).
    timesteps: Mapping[str, int] = field(default_factory=dict)
    #: ``gcd``: each timestep is the paper's gcd rule; ``free``: any candidate dividing its models.
    timestep_rule: TimestepRule = "gcd"
    #: Processors may get a phase (steps at ``phase + k * timestep``); off by default,
    #: so that existing mappings and results stay as they were.
    phases: bool = False
    time_limit: float | None = None
    #: Relative optimality gap at which HiGHS may stop.
    mip_gap: float = 1e-4
    #: Name of the generated SEA (default: ``<sla>-allocated``).
    sea: str | None = None
    #: The exact search's solver (through cvxpy), or ``none``.
    solver: str = "highs"
    #: Where the first verified mapping comes from.
    partitioner: str = "auto"
    #: The semidefinite lower bound on the traffic (``docs/allocation.md``).
    sdp_bound: str = "auto"

    @property
    def processor_names(self) -> tuple[str, ...]:
        if isinstance(self.processors, int):
            return tuple(f"lp{i + 1}" for i in range(self.processors))
        return self.processors

    def merged(self, **overrides: Any) -> AllocationOptions:
        """These options with every non-None override applied."""
        return replace(self, **{k: v for k, v in overrides.items() if v is not None})


def _names(value: Any, key: str, problems: list[str]) -> tuple[str, ...] | None:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        problems.append(f"`{key}` must be a list of model names")
        return None
    return tuple(value)


def _groups(value: Any, key: str, problems: list[str]) -> tuple[tuple[str, ...], ...]:
    if not isinstance(value, list):
        problems.append(f"`{key}` must be a list of groups (lists of model names)")
        return ()
    out: list[tuple[str, ...]] = []
    for i, g in enumerate(value):
        names = _names(g, f"{key}[{i}]", problems)
        if names is not None:
            if len(names) < 2:
                problems.append(f"`{key}[{i}]` must name at least two models")
            out.append(names)
    return tuple(out)


def _number(value: Any, key: str, problems: list[str], *, integer: bool = False) -> Any:
    wrong_type = isinstance(value, bool) or not isinstance(value, int | float)
    if wrong_type or (integer and not isinstance(value, int)) or value <= 0:
        kind = "a positive integer" if integer else "a positive number"
        problems.append(f"`{key}` must be {kind}, not `{value!r}`")
        return None
    return value


def _processors_option(v: Any, problems: list[str]) -> int | tuple[str, ...] | None:
    """``processors``: a count, or a list of distinct names."""
    if isinstance(v, list):
        names = _names(v, "processors", problems)
        if names is not None and (not names or len(set(names)) != len(names)):
            problems.append("`processors` must list distinct names, at least one")
        return names
    count: int | None = _number(v, "processors", problems, integer=True)
    return count


def parse_options(data: Any, file: str = "<options>") -> AllocationOptions:
    """Validate a parsed options mapping into :class:`AllocationOptions`.

    Raises:
        ConfigError: with every problem found, not only the first.
    """
    problems: list[str] = []
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(file, ("the options file must be a mapping of option: value",))
    for key in data:
        if key not in CONFIG_KEYS:
            problems.append(f"unknown option `{key}` (known: {', '.join(CONFIG_KEYS)})")
    kw: dict[str, Any] = {}
    if "processors" in data:
        procs = _processors_option(data["processors"], problems)
        if procs is not None:
            kw["processors"] = procs
    for key in ("exact", "phases"):
        if key in data:
            if not isinstance(data[key], bool):
                problems.append(f"`{key}` must be true or false")
            else:
                kw[key] = data[key]
    for key, allowed in (
        ("objective", OBJECTIVES),
        ("timestep_rule", TIMESTEP_RULES),
        ("solver", SOLVER_NAMES),
        ("partitioner", PARTITIONER_NAMES),
        ("sdp_bound", SDP_MODES),
    ):
        if key in data:
            if data[key] not in allowed:
                problems.append(f"`{key}` must be one of {', '.join(allowed)}")
            else:
                kw[key] = data[key]
    for key in ("load_bound", "time_limit", "mip_gap"):
        if key in data:
            v = _number(data[key], key, problems)
            if v is not None:
                kw[key] = float(v)
    if "sea" in data:
        if not isinstance(data["sea"], str):
            problems.append("`sea` must be a name")
        else:
            kw["sea"] = data["sea"]
    if "pinned" in data:
        v = data["pinned"]
        if not isinstance(v, dict) or not all(
            isinstance(k, str) and isinstance(p, str) for k, p in v.items()
        ):
            problems.append("`pinned` must map model names to processor names")
        else:
            kw["pinned"] = dict(v)
    if "timesteps" in data:
        v = data["timesteps"]
        if not isinstance(v, dict):
            problems.append("`timesteps` must map processor names to timesteps")
        else:
            ts: dict[str, int] = {}
            for k, t in v.items():
                if _number(t, f"timesteps.{k}", problems, integer=True) is not None:
                    ts[str(k)] = t
            kw["timesteps"] = ts
    for key in ("together", "apart"):
        if key in data:
            kw[key] = _groups(data[key], key, problems)
    if problems:
        raise ConfigError(file, tuple(problems))
    return AllocationOptions(**kw)


def load_options(path: str) -> AllocationOptions:
    """Read and validate an allocation options file.

    Raises:
        ConfigError: the file cannot be read, is not YAML, or has invalid options.
    """
    try:
        text = FsPath(path).read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ConfigError(path, (f"cannot read the file: {exc.strerror or exc}",)) from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(path, (f"not valid YAML{where}",)) from exc
    return parse_options(data, path)
