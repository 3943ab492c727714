"""Planner speed: ark's whole pipeline against scipy.sparse.csgraph on the identical lattice.

Run as ``python -m bench.bench_planner``. On ``maps/york-lab.ark`` (RoboticsLab to Jenkin, any start heading),
prints side by side in one run:

* ark: rasterise + distance field + free space + search + certificate check + peephole (``ark.plan``), after a
  JIT warm-up whose time is reported separately (cold compile in a fresh numba cache, and cache load);
* scipy: build the same lattice as a CSR matrix (vectorised numpy), then ``dijkstra`` (``shortest``) or
  ``dijkstra(unweighted=True)`` (``steps``, the breadth-first metric) from the same start states; the optimum
  is compared with ark's;
* the ratio, a scaling table at 0.1, 0.05 and 0.025 m, and memory per state.

Times are the median of several runs on one core (numba runs single-threaded here).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import ark
from ark.planner.grid import Grid
from ark.planner.lattice import LatticeSpec, forward_legal, state_index
from ark.planner.metrics import build_lattice
from ark.world.parser import load_world

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "maps" / "york-lab.ark"
START, GOAL = "RoboticsLab", "Jenkin"
RUNS = 5
# The search's scratch arrays (heap slot int32, heap key float64, heap state int32) live in numba's allocator,
# which tracemalloc does not see; they are added per state.
KERNEL_SCRATCH_BYTES = 4 + 8 + 4


def _median_ms(fn: Callable[[], Any], runs: int = RUNS) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times), out


def csr_lattice(lat: LatticeSpec) -> csr_matrix:
    """The lattice as a sparse matrix: rotations both ways where both states are free, legal forward moves."""
    K, H, W = lat.free.shape
    ids = np.arange(K * H * W, dtype=np.int64).reshape(K, H, W)
    fwd = forward_legal(lat.free, lat.swept, lat.swept_n)
    rows, cols, vals = [], [], []
    for k in range(K):
        for k2 in ((k + 1) % K, (k - 1) % K):
            both = lat.free[k] & lat.free[k2]
            rows.append(ids[k][both])
            cols.append(ids[k2][both])
            vals.append(np.full(int(both.sum()), lat.turn_cost))
        dx, dy = int(lat.vectors[k, 0]), int(lat.vectors[k, 1])
        r, c = np.nonzero(fwd[k])
        rows.append(ids[k, r, c])
        cols.append(ids[k, r + dy, c + dx])
        vals.append(lat.step_cost[k] * (lat.weight[r, c] + lat.weight[r + dy, c + dx]) * 0.5)
    n = K * H * W
    return csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def scipy_plan(world: ark.World, resolution: float, metric: str) -> tuple[float, float]:
    """The csgraph baseline end to end: ark's grid (the same rasterised input) and weights, then the CSR
    lattice and dijkstra from the same start states. Returns (least goal cost, ms)."""
    t = time.perf_counter()
    grid = Grid.from_world(world, resolution=resolution, headings=16)
    start, goal = grid.cell_of(*grid.places[START]), grid.cell_of(*grid.places[GOAL])
    assert start is not None and goal is not None
    lat = build_lattice(grid, metric, start_cell=start)
    K, (H, W) = lat.headings, lat.shape
    starts = [state_index(k, *start, (H, W)) for k in range(K) if lat.free[k][start]]
    graph = csr_lattice(lat)
    d = dijkstra(graph, indices=starts, min_only=True, unweighted=(metric == "steps"))
    best = float(min(d[state_index(k, *goal, (H, W))] for k in range(K)))
    return best, (time.perf_counter() - t) * 1e3


def warmup_times() -> tuple[float, float]:
    """(cold compile in a fresh numba cache, first call loading the cache) in ms, each in a new process."""
    code = (
        "import time; t=time.perf_counter(); import ark; from ark.world.parser import load_world; "
        f"w=load_world({str(MAP)!r}); ark.plan(w, {START!r}, {GOAL!r}, resolution=0.2, metric='uncertainty-bound'); "
        f"ark.plan(w, {START!r}, {GOAL!r}, resolution=0.2); print((time.perf_counter()-t)*1e3)"
    )
    out = []
    with tempfile.TemporaryDirectory() as cache:
        for _ in range(2):  # first: compile into the empty cache; second: load from it
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
            out.append(float(res.stdout.strip().splitlines()[-1]))
    return out[0], out[1]


def pipeline(world: ark.World, resolution: float, metric: str = "shortest") -> ark.PlanResult:
    """ark's full pipeline, world in, checked plan out."""
    return ark.plan(world, START, GOAL, metric=metric, resolution=resolution, headings=16)


def memory_per_state(world: ark.World, resolution: float) -> float:
    """Peak bytes per state of one plan: traced Python-side arrays plus the kernel's scratch arrays."""
    tracemalloc.start()
    result = pipeline(world, resolution)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / result.grid.n_states + KERNEL_SCRATCH_BYTES


def main() -> None:
    """Print the comparison, the warm-up, the scaling table and memory per state."""
    if not MAP.exists():
        print(f"{MAP} is missing: nothing to benchmark")
        return
    world = load_world(MAP)
    cold, cached = warmup_times()
    print(f"JIT warm-up (excluded below): cold compile {cold:.0f} ms, cached load {cached:.0f} ms "
          "(both include importing ark and two small plans)")
    pipeline(world, 0.05)  # warm this process
    print(f"\n{MAP.name} at 0.05 m, 16 headings, {START} -> {GOAL}:")
    header = f"{'metric':<10} {'states':>10} {'ark ms':>8} {'(search':>8} {'check)':>7} {'scipy ms':>9} {'ratio':>6}"
    print(header + "  cost")
    for metric in ("shortest", "steps"):
        ark_ms, result = _median_ms(lambda m=metric: pipeline(world, 0.05, m))  # type: ignore[misc]
        runs = [scipy_plan(world, 0.05, metric) for _ in range(3)]
        best = runs[0][0]
        sp_ms = statistics.median(ms for _, ms in runs)
        agree = "same" if abs(best - result.cost) <= 1e-9 * max(1.0, best) else f"DIFFERENT (scipy {best})"
        print(f"{metric:<10} {result.grid.n_states:>10} {ark_ms:>8.1f} {result.timings_ms['search']:>8.1f} "
              f"{result.timings_ms['check']:>7.1f} {sp_ms:>9.1f} {sp_ms / ark_ms:>5.1f}x  {result.cost:.4f} ({agree})")
    print("  (scipy = ark's grid and weights + build CSR + dijkstra; ark = the whole pipeline, certificate checked)")
    print("\nscaling (shortest):")
    print(f"{'resolution':>10} {'states':>10} {'ark ms':>8} {'scipy ms':>9} {'ratio':>6} {'bytes/state':>12}")
    for res in (0.1, 0.05, 0.025):
        ark_ms, result = _median_ms(lambda r=res: pipeline(world, r), runs=3)  # type: ignore[misc]
        _, sp_ms = scipy_plan(world, res, "shortest")
        mem = memory_per_state(world, res)
        print(f"{res:>10} {result.grid.n_states:>10} {ark_ms:>8.1f} {sp_ms:>9.1f} {sp_ms / ark_ms:>5.1f}x {mem:>12.1f}")


if __name__ == "__main__":
    main()
