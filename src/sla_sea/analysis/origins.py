"""The origin instants reaching each model instance of a ``from:`` group, memoised.

A ``from: S`` coincidence group is every simple path from ``S`` to the
consumer; they are never enumerated. The paths are factored through the
strongly connected components (:func:`sla_sea.analysis.pathdag.path_dag`), and the set of
origin instants of ``S`` reaching each model instance is propagated backwards
from the consumer instance, memoised on ``(model, instant)``. Each distinct
origin keeps one back-pointer, from which a witness (a real simple path and
its trace) is rebuilt. See ``docs/performance.md``.
"""

from __future__ import annotations

from sla_sea.analysis.graph import path_text
from sla_sea.analysis.pathdag import PathDag, Segment
from sla_sea.model import Dataflow, Path, Sea, Sla
from sla_sea.semantics.chain import Instance, Trace, warmup_end
from sla_sea.semantics.readrule import ReadRule, read_rule

#: A segment ending at some model, its read rules consumer side first, and the
#: dataflows entering its first model as (rule, producer); () at the source.
_Step = tuple[Segment, tuple[ReadRule, ...], tuple[tuple[ReadRule, str], ...]]

#: What a model instance depends on: another ``(model, instant)``, or (an int)
#: the source instance number ``k`` itself, for a segment starting at the source.
_Dep = tuple[str, int] | int


class OriginPropagator:
    """The origin instants of ``source`` reaching each model instance, memoised.

    A set of origins is a bit set (a Python int): bit ``k`` stands for the
    source instance ``offset + k * period``, so merging the sets of the
    dataflows entering an instance is one ``|`` per dataflow. ``origins(t)``
    lists the distinct origin instants reaching the consumer instance at
    ``t``; ``witness(t, o)`` rebuilds one simple path delivering ``o`` by
    following, backwards, any dependency whose set holds ``o``. A call costs
    the ``(model, instant)`` pairs it meets for the first time times the
    dataflows entering them; pairs met by earlier calls are free.
    """

    def __init__(self, sla: Sla, sea: Sea, dag: PathDag) -> None:
        self.dag = dag
        self._sla = sla
        src = sla.model(dag.source)
        self._src_offset = src.offset
        self._src_period = src.period
        rules: dict[Dataflow, ReadRule] = {}
        for segs in dag.segments.values():
            for seg in segs:
                for df in seg.hops:
                    rules[df] = read_rule(sla, sea, df)
        for ins in dag.entries.values():
            for df in ins:
                rules[df] = read_rule(sla, sea, df)
        self._exits: dict[str, list[_Step]] = {
            v: [
                (
                    seg,
                    tuple(rules[h] for h in reversed(seg.hops)),
                    ()
                    if seg.entry == dag.source
                    else tuple((rules[df], df.producer) for df in dag.entries[seg.entry]),
                )
                for seg in segs
            ]
            for v, segs in dag.segments.items()
        }
        self._memo: dict[tuple[str, int], int] = {}

    @property
    def states(self) -> int:
        """``(model, instant)`` pairs evaluated so far."""
        return len(self._memo)

    def steady_from(self, sla: Sla) -> int:
        """The first consumer instant from which no simple path reads an initial value.

        Exact: each path's warm-up ends at the fold of ``first_defined`` along
        it (:func:`~sla_sea.semantics.chain.warmup_end`), ``first_defined``
        is monotone, so the latest end over all paths is a max-plus dynamic
        programme over the same factorisation.
        """
        dag = self.dag
        latest: dict[str, int] = {}
        for v in dag.order:
            best: int | None = None
            for seg, back_rules, ins in self._exits[v]:
                if seg.entry == dag.source:
                    start = sla.model(dag.source).offset
                else:
                    start = max(r.first_defined(latest[p]) for r, p in ins)
                start = warmup_end(start, reversed(back_rules))
                best = start if best is None else max(best, start)
            assert best is not None
            latest[v] = best
        return latest[dag.consumer]

    def origins(self, t: int) -> tuple[int, ...]:
        """Distinct origin instants reaching the consumer instance at ``t``, oldest first.

        Raises:
            ValueError: a path reads an initial value at ``t`` (before ``steady_from``).
        """
        mask = self._solve((self.dag.consumer, t))
        out: list[int] = []
        k = 0
        while mask:
            low = (mask & -mask).bit_length() - 1
            k += low
            out.append(self._src_offset + k * self._src_period)
            mask >>= low + 1
            k += 1
        return tuple(out)

    def _solve(self, root: tuple[str, int]) -> int:
        memo = self._memo
        if root in memo:
            return memo[root]
        pending: dict[tuple[str, int], list[_Dep]] = {}
        stack = [root]
        while stack:
            key = stack[-1]
            if key in memo:
                stack.pop()
                continue
            deps = pending.get(key)
            if deps is None:
                deps = [d for _, d in self._deps(key)]
                pending[key] = deps
                missing = [d for d in deps if isinstance(d, tuple) and d not in memo]
                if missing:
                    stack.extend(missing)
                    continue
            mask = 0
            for d in deps:
                mask |= (1 << d) if isinstance(d, int) else memo[d]
            memo[key] = mask
            del pending[key]
            stack.pop()
        return memo[root]

    def _deps(self, key: tuple[str, int]) -> list[tuple[tuple[int, int], _Dep]]:
        """``((segment index, entry index or -1), dependency)`` of one model instance."""
        v, x = key
        deps: list[tuple[tuple[int, int], _Dep]] = []
        for si, (_, back_rules, ins) in enumerate(self._exits[v]):
            y = x
            for r in back_rules:
                got = r.read(y)
                if got is None:
                    raise ValueError(f"initial value read at {v}@{x}")
                y = got
            if not ins:
                deps.append(((si, -1), (y - self._src_offset) // self._src_period))
                continue
            for ei, (r, p) in enumerate(ins):
                z = r.read(y)
                if z is None:
                    raise ValueError(f"initial value read at {v}@{x}")
                deps.append(((si, ei), (p, z)))
        return deps

    def witness(self, t: int, origin: int) -> Trace:
        """One simple path bringing data of ``origin`` to the consumer at ``t``, traced.

        Raises:
            ValueError: ``origin`` does not reach the consumer instance at ``t``.
        """
        dag = self.dag
        k = (origin - self._src_offset) // self._src_period
        key = (dag.consumer, t)
        if not self._solve(key) >> k & 1:
            raise ValueError(f"no path brings {dag.source}@{origin} to {dag.consumer}@{t}")
        hops: list[Dataflow] = []
        times: list[int] = [t]
        while True:
            v, x = key
            # The first dependency holding the origin: the sets are exact, so
            # it always leads on to the source.
            (si, ei), dep = next(
                (b, d)
                for b, d in self._deps(key)
                if (d == k if isinstance(d, int) else self._memo[d] >> k & 1)
            )
            seg, back_rules, _ = self._exits[v][si]
            y = x
            for h, r in zip(reversed(seg.hops), back_rules, strict=True):
                got = r.read(y)
                assert got is not None
                y = got
                hops.append(h)
                times.append(y)
            if ei < 0:
                break
            assert isinstance(dep, tuple)
            hops.append(dag.entries[seg.entry][ei])
            times.append(dep[1])
            key = dep
        hops.reverse()
        times.reverse()
        path = Path(tuple(hops), text=path_text(self._sla, hops))
        return Trace(path, tuple(Instance(m, tt) for m, tt in zip(path.models, times, strict=True)))
