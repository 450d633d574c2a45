"""Why no mapping exists: every constraint that cannot hold alone, a small conflicting
set of the others, *and* the options.

First each SLA constraint is tried alone under the options: one that cannot hold
even alone is a conflict of its own, and all of them are named (with exactly one
processor per model, every coincidence between models on different processors
breaks: naming one of ten would hide nine). If the other constraints still
cannot hold together, deletion filtering finds a minimal set among them: each is
dropped in turn and the rest re-solved; if the rest is still infeasible it stays
dropped. The same is then done with the requirements given as options (each
pin, each ``--together`` or ``--apart`` group, each fixed timestep, the load
bound, "exactly N"), so that the explanation names the option the user typed
(``--apart controller,monitor``) beside the constraints.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from sla_sea.allocator.config import AllocationOptions
from sla_sea.model import Constraint, Sla

#: ``(options, constraints) -> feasible?`` (None: not decided in time).
Feasible = Callable[[AllocationOptions, Sequence[Constraint]], bool | None]


@dataclass(frozen=True, slots=True)
class Requirement:
    """One requirement given as an option: how the user wrote it, and how to drop it."""

    label: str
    drop: Callable[[AllocationOptions], AllocationOptions]


def _without_pin(m: str) -> Callable[[AllocationOptions], AllocationOptions]:
    return lambda o: replace(o, pinned={k: v for k, v in o.pinned.items() if k != m})


def _without_group(
    key: str, g: tuple[str, ...]
) -> Callable[[AllocationOptions], AllocationOptions]:
    def drop(o: AllocationOptions) -> AllocationOptions:
        kept = tuple(x for x in getattr(o, key) if x != g)
        return replace(o, together=kept) if key == "together" else replace(o, apart=kept)

    return drop


def _without_timestep(p: str) -> Callable[[AllocationOptions], AllocationOptions]:
    return lambda o: replace(o, timesteps={k: v for k, v in o.timesteps.items() if k != p})


def requirements(opts: AllocationOptions, n_proc: int) -> tuple[Requirement, ...]:
    """Every requirement of ``opts`` that deletion filtering may drop, as command-line text."""
    out = [Requirement(f"--pin {m}={p}", _without_pin(m)) for m, p in opts.pinned.items()]
    for key in ("together", "apart"):
        for g in getattr(opts, key):
            out.append(Requirement(f"--{key} {','.join(g)}", _without_group(key, g)))
    for p, t in opts.timesteps.items():
        out.append(Requirement(f"--timestep {p}={t}", _without_timestep(p)))
    if opts.load_bound is not None:
        out.append(
            Requirement(f"--load-bound {opts.load_bound:g}", lambda o: replace(o, load_bound=None))
        )
    if opts.exact and n_proc > 1:
        out.append(Requirement(f"--processors {n_proc}", lambda o: replace(o, exact=False)))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class Conflict:
    #: Every constraint named: those that cannot hold alone, then the joint set.
    constraints: tuple[str, ...]
    options: tuple[str, ...]
    minimal: bool
    #: True when the options conflict even without any SLA constraint.
    structural: bool
    #: The constraints that cannot hold even alone (each one a conflict of its own).
    alone: tuple[str, ...] = ()


def explain(sla: Sla, opts: AllocationOptions, n_proc: int, feasible: Feasible) -> Conflict:
    """Each constraint alone, deletion filtering over the rest, then over the options."""
    structural = feasible(opts, ()) is False
    alone: list[Constraint] = []
    minimal = True
    for c in () if structural else sla.constraints:
        verdict = feasible(opts, [c])
        if verdict is None:
            minimal = False
            break
        if not verdict:
            alone.append(c)
    rest = [c for c in sla.constraints if c not in alone]
    keep: list[Constraint] = []
    if minimal and not structural and (not alone or feasible(opts, rest) is False):
        keep, minimal = _deletion_filter(opts, rest, feasible)
    named: list[str] = []
    current = opts
    if minimal:
        for req in requirements(opts, n_proc):
            trial_opts = req.drop(current)
            verdict = feasible(trial_opts, [*alone, *keep])
            if verdict is None:
                minimal = False
                break
            if verdict:
                named.append(req.label)
            else:
                current = trial_opts
    return Conflict(
        tuple(c.name for c in (*alone, *keep)),
        tuple(named),
        minimal,
        structural,
        alone=tuple(c.name for c in alone),
    )


def _deletion_filter(
    opts: AllocationOptions, constraints: Sequence[Constraint], feasible: Feasible
) -> tuple[list[Constraint], bool]:
    """A minimal infeasible subset of ``constraints`` (and whether it was finished in time)."""
    keep = list(constraints)
    for c in list(keep):
        trial = [k for k in keep if k is not c]
        verdict = feasible(opts, trial)
        if verdict is None:
            return keep, False
        if not verdict:
            keep = trial
    return keep, True


def phrase(conflict: Conflict, opts: AllocationOptions, n_proc: int) -> str:
    """The explanation in one sentence."""
    count = f"{'exactly' if opts.exact else 'at most'} {n_proc} processor{'s' * (n_proc != 1)}"
    named = [f"`{o}`" for o in conflict.options if not o.startswith("--processors")]
    with_ = ", ".join([count, *named])
    if conflict.structural:
        return (
            "no mapping exists even without the SLA constraints: the processor "
            f"requirements conflict ({with_})"
        )
    parts: list[str] = []
    alone = [f"`{n}`" for n in conflict.alone]
    if len(alone) == 1:
        parts.append(f"{alone[0]} cannot hold with {with_}, even alone")
    elif len(alone) == 2:
        parts.append(f"neither {alone[0]} nor {alone[1]} can hold with {with_}, even alone")
    elif alone:
        parts.append(f"{len(alone)} constraints cannot hold with {with_}, not one even alone")
    joint = [f"`{n}`" for n in conflict.constraints if n not in conflict.alone]
    if joint:
        if len(joint) == 1:
            head = f"{joint[0]} cannot hold"
        elif len(joint) == 2:
            head = f"{joint[0]} and {joint[1]} cannot both hold"
        else:
            head = f"{_joined(joint)} cannot all hold"
        parts.append(f"{head} with {with_}")
    text = "; and ".join(parts)
    if not conflict.minimal:
        text += " (time limit reached: the set may not be minimal)"
    return text


def _joined(quoted: list[str]) -> str:
    return quoted[0] if len(quoted) == 1 else f"{', '.join(quoted[:-1])} and {quoted[-1]}"
