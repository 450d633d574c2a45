"""Allocation options: what the allocator honours and optimises, and their checks.

They come from keyword arguments (``allocate(sla, processors=3)``, checked by
:func:`option_problems`), the command line, or an options file
(``allocation.yaml``), which the input boundary reads like every other file, with
located diagnostics (``loading/allocation_file.py``). The file lets an engineer
keep the requirements of repeated allocations (pinned hardware-in-the-loop
models, load bounds, fixed timesteps) next to the model file; its format is
documented in ``docs/allocation.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from sla_sea.model import EXCHANGES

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
    "exchange",
)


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
    #: How the mapping's processors exchange values (``docs/semantics.md``, the read
    #: rule): at every step, or at common step boundaries as libcosim does.
    exchange: str = "every-step"

    @property
    def processor_names(self) -> tuple[str, ...]:
        if isinstance(self.processors, int):
            return tuple(f"lp{i + 1}" for i in range(self.processors))
        return self.processors

    def merged(self, **overrides: Any) -> AllocationOptions:
        """These options with every non-None override applied."""
        return replace(self, **{k: v for k, v in overrides.items() if v is not None})


def _positive(value: object, integer: bool = False) -> bool:
    kinds = int if integer else int | float
    return isinstance(value, kinds) and not isinstance(value, bool) and value > 0


def _group_problems(key: str, groups: object) -> list[str]:
    if not isinstance(groups, tuple):
        return [f"`{key}` must be a sequence of groups of model names"]
    problems: list[str] = []
    for i, g in enumerate(groups, start=1):
        if not isinstance(g, tuple) or not all(isinstance(m, str) for m in g):
            problems.append(f"group {i} of `{key}` must be a sequence of model names")
        elif len(set(g)) < 2:
            problems.append(f"group {i} of `{key}` must name at least two different models")
    return problems


def option_problems(opts: AllocationOptions) -> list[str]:
    """What is wrong with options built in Python (the options file reports its own, located).

    The same rules as the file: counts and timesteps positive integers, numbers
    positive, each choice one of its names, groups of at least two models.
    """
    problems: list[str] = []
    procs = opts.processors
    if isinstance(procs, tuple):
        if not procs or len(set(procs)) != len(procs) or not all(isinstance(p, str) for p in procs):
            problems.append("`processors` must list distinct processor names, at least one")
    elif not _positive(procs, integer=True):
        problems.append(f"`processors` must be a positive integer, not `{procs!r}`")
    for key, allowed in (
        ("objective", OBJECTIVES),
        ("timestep_rule", TIMESTEP_RULES),
        ("solver", SOLVER_NAMES),
        ("partitioner", PARTITIONER_NAMES),
        ("sdp_bound", SDP_MODES),
        ("exchange", EXCHANGES),
    ):
        value = getattr(opts, key)
        if value not in allowed:
            problems.append(f"`{key}` must be one of {', '.join(allowed)}, not `{value!r}`")
    for key in ("load_bound", "time_limit", "mip_gap"):
        value = getattr(opts, key)
        if value is not None and not _positive(value):
            problems.append(f"`{key}` must be a positive number, not `{value!r}`")
    problems.extend(
        f"the timestep of `{p}` must be a positive integer, not `{t!r}`"
        for p, t in opts.timesteps.items()
        if not _positive(t, integer=True)
    )
    if opts.exchange == "common-steps" and opts.phases:
        problems.append("`phases` cannot go with `exchange: common-steps` (steps count from 0)")
    problems.extend(_group_problems("together", opts.together))
    problems.extend(_group_problems("apart", opts.apart))
    return problems
