"""Planning to a set of goal states under any metric, with a checked certificate.

:func:`solve` answers "the cheapest path from the start states to any state of a goal mask" on the lattice of a
metric, with :mod:`ark.planner.labels` (one or two phases) and :mod:`ark.planner.label_certificate` (checked):

- ``steps``, ``shortest``, ``clearance``: one additive phase;
- ``uncertainty`` (the paper's metric, exact): the least largest uncertainty ``B*`` (metres driven since the last
  fix, maximised along the path: ``MINIMAX``), then the cheapest ``shortest`` cost among paths whose uncertainty
  never exceeds ``B*`` (``BOUNDED``);
- ``uncertainty-bound``: the lower-bound field of :mod:`ark.planner.metrics` (``FIELD``), then the cheapest path
  through cells at or below its optimum.

:func:`to_result` turns the answer into an ``ark.PlanResult`` (poses, peephole segments, certificate, verdict).
"""

from __future__ import annotations

import math
import time

import numpy as np
import numpy.typing as npt

from ark.planner.api import PlanResult, path_poses
from ark.planner.grid import Grid
from ark.planner.label_certificate import LabelCertificate, LabelProblem, check
from ark.planner.labels import ADDITIVE, BOUNDED, FIELD, MINIMAX, LabelSearch, search
from ark.planner.lattice import LatticeSpec, move_vectors
from ark.planner.peephole import segments_of

__all__ = ["move_lengths", "solve", "to_result"]

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]


def move_lengths(grid: Grid) -> FloatArray:
    """Metres a forward move along each heading drives."""
    vecs = move_vectors(grid.headings)
    lengths: FloatArray = np.hypot(vecs[:, 0], vecs[:, 1]).astype(np.float64) * grid.resolution
    return lengths


def _certificate(
    out: LabelSearch, *, restrict: bool = False, first: LabelCertificate | None = None
) -> LabelCertificate:
    reached = out.goal >= 0
    return LabelCertificate(
        "optimal" if reached else "unreachable", out.mode, out.value, out.a, out.x, out.state,
        out.path() if reached else None, out.limit, restrict, first,
    )


def solve(problem: LabelProblem, metric: str) -> LabelCertificate:
    """The optimal path to ``problem.goal`` under ``metric`` (see the module docstring), as a certificate."""
    lat, starts, goal = problem.lattice, problem.starts, problem.goal
    if metric == "uncertainty":
        first = _certificate(search(lat, starts, goal, mode=MINIMAX, fix=problem.fix, length=problem.length))
        if not math.isfinite(first.value):
            return first
        second = search(lat, starts, goal, mode=BOUNDED, fix=problem.fix, length=problem.length, limit=first.value)
        return _certificate(second, first=first)
    if metric == "uncertainty-bound":
        first = _certificate(search(lat, starts, goal, mode=FIELD))
        if not math.isfinite(first.value):
            return first
        second = search(lat.restricted(first.value, strict=False), starts, goal, mode=ADDITIVE, limit=first.value)
        return _certificate(second, restrict=True, first=first)
    return _certificate(search(lat, starts, goal, mode=ADDITIVE))


def to_result(grid: Grid, lattice: LatticeSpec, metric: str, problem: LabelProblem, cert: LabelCertificate,
              *, verify: bool, timings: dict[str, float], t0: float) -> PlanResult:
    """The :class:`~ark.planner.api.PlanResult` of a goal-set answer; a rejected certificate is never a plan."""
    t = time.perf_counter()
    verdict = check(cert, problem) if verify else None
    timings["check"] = (time.perf_counter() - t) * 1e3
    ok = cert.kind == "optimal"
    reason = "ok" if ok else ("start-in-collision" if cert.kind == "endpoint" else "unreachable")
    if verdict is not None and not verdict.ok:
        ok, reason = False, f"certificate-rejected: {verdict.message}"
    path = cert.path if ok and cert.path is not None else np.zeros(0, dtype=np.int64)
    poses, length_m = path_poses(grid, path)
    segments = tuple(segments_of(path, grid.shape, grid.headings, grid.origin, grid.resolution)) if ok else ()
    timings["total"] = (time.perf_counter() - t0) * 1e3
    cost = cert.value if ok else math.inf
    return PlanResult(
        ok=ok, reason=reason, metric=metric, poses=tuple(poses), cost=cost,
        length_m=length_m if ok else math.inf, segments=segments, certificate=cert, verdict=verdict, grid=grid,
        lattice=lattice, states=path, bottleneck=cert.bottleneck if ok else None, timings_ms=timings,
    )
