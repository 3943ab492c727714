"""The exact uncertainty metric against its lower bound, on ``maps/york-lab.ark`` (RoboticsLab to Jenkin).

Run as ``python -m bench.bench_uncertainty [RESOLUTION ...]`` (default 0.1 and 0.05 m). For each resolution,
prints side by side: the lower bound ``uncertainty-bound`` (baseline: the distance field to the nearest fix cell,
a bottleneck search then a restricted shortest search) and the exact ``uncertainty`` (camera fixes, labels carrying
the distance since the last fix, two label-setting phases), each the median of 3 ``ark.plan`` calls after a warm-up,
with the certificate check included; the states labelled; each metric's own optimum (``opt``: the bound's is over
its 2-D sonar-range fix cells, so it is not the exact metric's quantity); ``true unc``, the path's largest distance
driven since a camera fix, the exact metric's objective evaluated on both paths (the exact one is the least
possible); the path lengths; and the ratios exact / bound.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

import ark
from ark.planner.goalset import move_lengths
from ark.planner.grid import Grid
from ark.planner.label_certificate import LabelCertificate, LabelProblem, objective
from ark.planner.labels import MINIMAX
from ark.planner.uncertainty import fix_states
from ark.world.parser import load_world

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "maps" / "york-lab.ark"
START, GOAL = "RoboticsLab", "Jenkin"


def _timed(grid: Grid, metric: str) -> tuple[float, ark.PlanResult]:
    times = []
    result = ark.plan(grid, START, GOAL, metric=metric)  # warm-up (JIT cache load)
    for _ in range(3):
        t = time.perf_counter()
        result = ark.plan(grid, START, GOAL, metric=metric)
        times.append(time.perf_counter() - t)
    return statistics.median(times), result


def _true_uncertainty(result: ark.PlanResult, fix: object) -> float:
    """The exact metric's objective (largest metres driven since a camera fix) along the plan's states."""
    lat = result.lattice
    assert lat is not None
    starts = result.states[:1]
    problem = LabelProblem(lat, starts, np.zeros(lat.free.shape, dtype=bool), fix, move_lengths(result.grid))  # type: ignore[arg-type]
    value = objective(problem, LabelCertificate("optimal", MINIMAX, 0.0), result.states)
    return float("nan") if value is None else value


def main(resolutions: list[float]) -> None:
    """Print the comparison table."""
    world = load_world(MAP)
    print(f"{MAP.name}: {START} -> {GOAL}; baseline uncertainty-bound, candidate uncertainty (exact)")
    print(f"{'res m':>6} {'metric':>18} {'time s':>8} {'states':>10} {'opt m':>8} {'true unc m':>10} "
          f"{'length m':>9} {'checked':>8}")
    for res in resolutions:
        grid = Grid.from_world(world, resolution=res, headings=16)
        fix = fix_states(grid)
        rows = {}
        for metric in ("uncertainty-bound", "uncertainty"):
            elapsed, result = _timed(grid, metric)
            true = _true_uncertainty(result, fix)
            rows[metric] = (elapsed, result, true)
            print(f"{res:>6g} {metric:>18} {elapsed:>8.3f} {result.certificate.labelled_states:>10} "
                  f"{result.bottleneck if result.bottleneck is not None else float('nan'):>8.3f} {true:>10.3f} "
                  f"{result.length_m:>9.2f} {result.checked!s:>8}")
        (tb, rb, ub), (te, re, ue) = rows["uncertainty-bound"], rows["uncertainty"]
        print(f"{res:>6g} {'ratio exact/bound':>18} {te / tb:>8.2f} "
              f"{re.certificate.labelled_states / max(1, rb.certificate.labelled_states):>10.2f} {'':>8} "
              f"{ue / ub:>10.2f} {re.length_m / rb.length_m:>9.2f}")


if __name__ == "__main__":  # pragma: no cover
    main([float(a) for a in sys.argv[1:]] or [0.1, 0.05])
