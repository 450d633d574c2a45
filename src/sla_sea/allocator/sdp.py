r"""A rigorous lower bound on the traffic from ANY multipliers of its semidefinite relaxation.

**The relaxation.** A partition of the ``n`` models into at most ``k`` blocks is
the 0/1 matrix ``Y`` with ``Y_ij = 1`` when ``i`` and ``j`` share a block. With
``W`` the symmetric matrix of dataflow counts between two models (zero
diagonal) and ``w`` their total, the traffic is
``w - <W, Y> / 2 = w + <C, Y>`` with ``C = -W / 2``. Every such ``Y`` satisfies

- ``diag Y = 1``;
- ``Z = k Y - J`` is positive semidefinite (``J`` the all-ones matrix): with
  ``v_1..v_p`` the blocks' indicator vectors, ``p <= k``,
  ``x' Z x = k sum_b (v_b' x)^2 - (sum_b v_b' x)^2 >= 0`` by Cauchy-Schwarz;
- ``Y l <= B`` (``l`` the models' loads): row ``i`` is the load of ``i``'s block;
- ``Y >= 0`` entrywise;
- the triangle inequalities ``Y_ij + Y_jk - Y_ik <= 1`` (``i`` with ``j`` and
  ``j`` with ``k`` put ``i`` with ``k``), added only where the relaxation's
  solution breaks them (``sdp_solve.py``).

It ignores the timing constraints, pins, ``--together`` and ``--apart``: every
mapping the allocator may return is such a partition, so a lower bound on the
traffic over these ``Y`` bounds the allocation too.

**The bound (weak duality, made safe).** Take any ``mu`` (free, one per model),
any ``lam >= 0`` (one per model), any symmetric ``N >= 0`` entrywise and any
``t >= 0`` (one per triangle row ``T``, written ``<T, Y> <= 1`` with ``T``
symmetric). For a partition ``Y`` the terms ``mu_i (Y_ii - 1)`` vanish, and
``lam' (Y l - B)``, ``-<N, Y>`` and ``t_T (<T, Y> - 1)`` are ``<= 0``, so

``<C, Y> >= <C, Y> + sum_i mu_i (Y_ii - 1) + lam' (Y l - B) - <N, Y>
+ sum_T t_T (<T, Y> - 1) = <A, Y> - sum(mu) - B sum(lam) - sum(t)``

with ``A = C + Diag(mu) + (lam l' + l lam') / 2 - N + sum_T t_T T`` (symmetric). Write
``Y = (Z + J) / k``: ``<A, Y> = (<A, Z> + 1' A 1) / k``. ``Z`` is positive
semidefinite with trace ``n (k - 1)`` (its diagonal is ``k - 1``), so
``<A, Z> >= lambda_min(A) trace Z = lambda_min(A) n (k - 1)`` (expand ``Z`` in
the eigenbasis of ``A``). Hence, for EVERY partition within the load bound,

``traffic >= w - sum(mu) - B sum(lam) - sum(t) + (1' A 1 + n (k - 1) lambda_min(A)) / k``.

No optimality of the multipliers is assumed: an inexact first-order solution,
or garbage, still gives a valid bound (only a weaker one). This is the
"verified bound from an approximate dual" of Jansson, Chaykin and Keil
(rigorous error bounds for semidefinite programming, 2007); the spectral bundle
method of Helmberg and Rendl uses the same identity. When the multipliers are
the optimal dual, ``A`` is ``k`` times the dual matrix of ``Z ⪰ 0`` and
``lambda_min(A) = 0`` up to the solver's accuracy: the bound is the SDP's value.
:func:`safe_bound` first clips ``lam``, ``N`` and ``t`` to their signs, and takes off
a margin for the rounding of ``eigvalsh`` (``n eps ||A||``, with room to
spare). The traffic is a whole number, so the bound may be rounded up.

**Hand-worked cases** (``tests/test_allocator_sdp.py``):

- Triangle ``a-b-c``, unit loads, 2 processors, load bound 2: a processor
  holds at most two models, so one model is alone and the least traffic is 2.
  The relaxation: with ``X = 2 Y - J``, the load rows give ``X 1 <= 1``, whose
  sum is ``3 + 2 sum_e X_e <= 3``; traffic ``= sum_e (1 - X_e) / 2 >= 3 / 2``,
  reached by ``X = I`` (``Y_e = 1/2 >= 0``). The SDP value is 1.5; rounded up, 2:
  the optimum.
- 4-cycle ``a-b-c-d-a``, unit loads, 2 processors, load bound 2: 2 + 2 models;
  ``{a, b}, {c, d}`` cuts 2 edges, ``{a, c}, {b, d}`` 4, so the least traffic is
  2. The rows give ``X 1 <= 0``, and ``1' X 1 >= 0`` (semidefinite), so
  ``X 1 = 0``: the bisection SDP, whose value on a cycle of 4 is
  ``n lambda_2(L) / 4 = 4 * 2 / 4 = 2`` (``L`` the Laplacian): the optimum.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sla_sea.allocator.encoding import model_load
from sla_sea.model import Sla
from sla_sea.optional import require

#: The checker's tolerance on the load bound (``verify.py``): a mapping that the
#: allocator may return can exceed the bound by this much, so the SDP allows it too.
LOAD_TOLERANCE = (1e-9, 1e-12)
#: Relative rounding allowance on the smallest eigenvalue (numpy's ``eigvalsh``
#: is backward stable: its error is a modest multiple of ``n eps ||A||``).
EIG_MARGIN = 1e-9


@dataclass(frozen=True, slots=True)
class SdpInstance:
    """The data of the relaxation: dataflow counts, loads, load bound, processors."""

    #: Dataflows between models ``i`` and ``j`` (either direction), ``i != j``.
    weights: tuple[tuple[int, ...], ...]
    loads: tuple[float, ...]
    load_bound: float
    processors: int

    @property
    def total(self) -> int:
        """Dataflows between two different models (the traffic with one model per block)."""
        return sum(sum(row) for row in self.weights) // 2


def instance(sla: Sla, processors: int, load_bound: float) -> SdpInstance:
    """The relaxation's data for ``sla`` on at most ``processors`` processors."""
    models = sla.model_names
    index = {m: i for i, m in enumerate(models)}
    w = [[0] * len(models) for _ in models]
    for df in sla.dataflows:
        a, b = index[df.producer], index[df.consumer]
        if a != b:
            w[a][b] += 1
            w[b][a] += 1
    rel, absolute = LOAD_TOLERANCE
    return SdpInstance(
        tuple(tuple(row) for row in w),
        tuple(model_load(sla, m) for m in models),
        load_bound * (1 + rel) + absolute,
        processors,
    )


def safe_bound(  # noqa: PLR0917 - one argument per family of multipliers
    inst: SdpInstance,
    mu: Sequence[float] | Any,
    lam: Sequence[float] | Any,
    nonneg: Any = None,
    triangles: Any = None,
    tri: Any = None,
) -> float:
    """A lower bound on the traffic of every partition within the load bound.

    ``mu`` (diagonal), ``lam`` (load rows), ``nonneg`` (an ``n x n`` matrix for
    ``Y >= 0``, or None) and ``tri`` (one per row ``(i, j, k)`` of
    ``triangles``: ``Y_ij + Y_jk - Y_ik <= 1``) may be any numbers: ``lam``,
    ``nonneg`` and ``tri`` are clipped to their signs and the formula of the
    module docstring holds for every value. Not rounded up (:func:`whole_bound`).
    """
    np: Any = require("numpy", purpose="the semidefinite bound", extra="allocate")
    n, k = len(inst.loads), inst.processors
    if n == 0:
        return 0.0
    w = np.array(inst.weights, dtype=float)
    loads = np.array(inst.loads, dtype=float)
    mu_v = np.nan_to_num(np.asarray(mu, dtype=float).reshape(n))
    lam_v = np.maximum(np.nan_to_num(np.asarray(lam, dtype=float).reshape(n)), 0.0)
    a = -w / 2 + np.diag(mu_v) + (np.outer(lam_v, loads) + np.outer(loads, lam_v)) / 2
    if nonneg is not None:
        nn = np.nan_to_num(np.asarray(nonneg, dtype=float).reshape(n, n))
        a -= np.maximum((nn + nn.T) / 2, 0.0)
    t_sum = 0.0
    if triangles is not None and tri is not None and len(triangles):
        t = np.maximum(np.nan_to_num(np.asarray(tri, dtype=float).ravel()), 0.0)
        i, j, m = np.asarray(triangles, dtype=int).T
        for r, c, sign in ((i, j, 1.0), (j, m, 1.0), (i, m, -1.0)):
            np.add.at(a, (r, c), sign * t / 2)
            np.add.at(a, (c, r), sign * t / 2)
        t_sum = float(t.sum())
    low = float(np.linalg.eigvalsh(a)[0])
    low -= EIG_MARGIN * n * (1.0 + float(np.linalg.norm(a)))
    value = (
        inst.total
        - float(mu_v.sum())
        - inst.load_bound * float(lam_v.sum())
        - t_sum
        + (float(a.sum()) + n * (k - 1) * low) / k
    )
    return value if math.isfinite(value) else 0.0


def whole_bound(value: float) -> float:
    """The traffic is a whole number: a bound ``v`` gives ``ceil(v)`` (less an allowance)."""
    return float(max(0, math.ceil(value - 1e-6)))
