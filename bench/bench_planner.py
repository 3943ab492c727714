"""Planner speed: ark's whole pipeline against scipy.sparse.csgraph on the identical lattice.

Run as ``python -m bench.bench_planner``. On ``maps/york-lab.ark`` (RoboticsLab to Jenkin, any start heading),
prints side by side in one run:

* ark: rasterise + distance field + free space + search + certificate check + peephole (``ark.plan``), after a
  JIT warm-up whose time is reported separately (cold compile in a fresh numba cache, and cache load);
* scipy: build the same lattice as a CSR matrix (vectorised numpy), then ``dijkstra`` (``shortest``) or
  ``dijkstra(unweighted=True)`` (``steps``, the breadth-first metric) from the same start states; the optimum
  is compared with ark's;
* the ratio, a scaling table at 0.1, 0.05 and 0.025 m, and peak memory per state (RSS delta, fresh process);
* a large-map case: a 27 M-state warehouse-sized map built from the bundled AWS warehouse map (see
  :func:`big_raster`) at its native 0.03 m, timed against York in the same run, and scipy's ratio on the same
  map at resolutions scipy's CSR lattice fits in memory.

Times are the median of several runs on one core (numba runs single-threaded here), in CPU time of the
process (``--wall`` for wall time, ``--best`` for the least of the runs); the per-stage ``timings_ms`` of a
plan are wall time. ``--cases=york,big`` runs only some parts (``warmup``, ``york``, ``scaling``, ``big``).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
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
# CPU time of this process: both sides run on one core, and it stays meaningful on a shared, loaded machine
# (wall time there mostly measures the other processes). ``--wall`` switches to wall time.
CLOCK = time.perf_counter if "--wall" in sys.argv else time.process_time
MAP = ROOT / "maps" / "york-lab.ark"
START, GOAL = "RoboticsLab", "Jenkin"
RUNS = 5
# ``--best``: the least of the runs instead of their median (on a shared machine, the run least disturbed).
SUMMARY = min if "--best" in sys.argv else statistics.median
# ``--cases york,scaling,big``: only those parts (default: all, with the JIT warm-up).
CASES = next((a.split("=", 1)[1].split(",") for a in sys.argv if a.startswith("--cases=")),
             ["warmup", "york", "scaling", "big"])


def _median_ms(fn: Callable[[], Any], runs: int = RUNS) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(runs):
        out = None  # the previous result is freed outside the timed call
        t = CLOCK()
        out = fn()
        times.append((CLOCK() - t) * 1e3)
    return SUMMARY(times), out


def csr_lattice(lat: LatticeSpec) -> csr_matrix:
    """The lattice as a sparse matrix: rotations both ways where both states are free, legal forward moves."""
    free = lat.is_free()
    K, H, W = free.shape
    ids = np.arange(K * H * W, dtype=np.int64).reshape(K, H, W)
    fwd = forward_legal(lat.free, lat.swept, lat.swept_n)
    rows, cols, vals = [], [], []
    for k in range(K):
        for k2 in ((k + 1) % K, (k - 1) % K):
            both = free[k] & free[k2]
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
    t = CLOCK()
    grid = Grid.from_world(world, resolution=resolution, headings=16)
    start, goal = grid.cell_of(*grid.places[START]), grid.cell_of(*grid.places[GOAL])
    assert start is not None and goal is not None
    lat = build_lattice(grid, metric, start_cell=start)
    K, (H, W) = lat.headings, lat.shape
    starts = [state_index(k, *start, (H, W)) for k in range(K) if lat.is_free()[k][start]]
    graph = csr_lattice(lat)
    d = dijkstra(graph, indices=starts, min_only=True, unweighted=(metric == "steps"))
    best = float(min(d[state_index(k, *goal, (H, W))] for k in range(K)))
    return best, (CLOCK() - t) * 1e3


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


def rss_per_state(setup: str, call: str) -> float:
    """Peak resident bytes one plan adds, per lattice state, sampled in a fresh process: ``setup`` builds the
    input (and warms the JIT on a small map), then ``call`` (an expression giving a PlanResult) runs once."""
    # The JIT's cache load peaks above a plan's own memory, so the high-water mark cannot be used: a thread
    # samples the resident set every millisecond while the plan runs (the kernels release the GIL).
    code = (
        "import threading, time, ark\n" + setup + "\n"
        "rss = lambda: int(open('/proc/self/statm').read().split()[1]) * 4096\n"
        "before, peak, done = rss(), [0], threading.Event()\n"
        "def sample():\n"
        "    while not done.is_set():\n"
        "        peak[0] = max(peak[0], rss()); time.sleep(0.001)\n"
        "t = threading.Thread(target=sample); t.start()\n"
        f"result = {call}\n"
        "done.set(); t.join()\n"
        "print((max(peak[0], rss()) - before) / result.grid.n_states)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return float(out.stdout.strip().splitlines()[-1])


def memory_per_state(world: ark.World, resolution: float) -> float:
    """Peak bytes per state of one York plan (RSS delta in a fresh process)."""
    setup = (f"from ark.world.parser import load_world\nw = load_world({str(MAP)!r})\n"
             f"ark.plan(w, {START!r}, {GOAL!r}, resolution=0.2)")
    return rss_per_state(setup, f"ark.plan(w, {START!r}, {GOAL!r}, resolution={resolution}, headings=16)")


BIG_SHAPE = (1006, 1674)  # a Nav2 warehouse map's size at its native 0.03 m
BIG_RES = 0.03


def big_raster() -> ark.OccupancyRaster:
    """A warehouse-sized native-resolution map: the explored part of the bundled AWS small warehouse map
    (``maps/ros/aws_small_warehouse_002``, 0.02 m) tiled 2 x 2 and read at 0.03 m cells (so every
    feature is 1.5 times larger), cropped to 1006 x 1674 cells (30 m x 50 m); unknown cells are left free."""
    from ark.world import rosmap
    from ark.world.raster import OccupancyRaster

    r = rosmap.load(ROOT / "maps" / "ros" / "aws_small_warehouse_002" / "map.yaml")
    known = ~r.unknown
    rows, cols = np.nonzero(known.any(axis=1))[0], np.nonzero(known.any(axis=0))[0]
    occ = r.occupied[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    tile = np.ascontiguousarray(np.tile(occ, (2, 2))[: BIG_SHAPE[0], : BIG_SHAPE[1]])
    return OccupancyRaster(tile, np.zeros_like(tile), BIG_RES, (0.0, 0.0), source="tiled aws_small_warehouse_002")


def big_endpoints(raster: ark.OccupancyRaster) -> tuple[tuple[float, float], tuple[float, float]]:
    """Two far-apart corners of the largest free component at the big map's own resolution."""
    from scipy import ndimage

    grid = Grid.from_raster(raster, headings=16)
    labels, _ = ndimage.label(grid.free[0])
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    ys, xs = np.nonzero(labels == sizes.argmax())
    i, j = int(np.argmin(xs + ys)), int(np.argmax(xs + ys))
    return grid.centre_of(int(ys[i]), int(xs[i])), grid.centre_of(int(ys[j]), int(xs[j]))


def scipy_raster(raster: ark.OccupancyRaster, resolution: float, a: tuple[float, float],
                 b: tuple[float, float]) -> tuple[float, float, int]:
    """The csgraph baseline on a raster: (least goal cost, ms, states)."""
    t = CLOCK()
    grid = Grid.from_raster(raster, resolution=resolution, headings=16)
    start, goal = grid.cell_of(*a), grid.cell_of(*b)
    assert start is not None and goal is not None
    lat = build_lattice(grid, "shortest")
    K, (H, W) = lat.headings, lat.shape
    starts = [state_index(k, *start, (H, W)) for k in range(K) if lat.is_free()[k][start]]
    d = dijkstra(csr_lattice(lat), indices=starts, min_only=True)
    best = float(min(d[state_index(k, *goal, (H, W))] for k in range(K)))
    return best, (CLOCK() - t) * 1e3, grid.n_states


def big_map(york_ms: float, york_states: int) -> None:
    """The large-map case: ark at native resolution against York in the same run; scipy at a coarser one."""
    raster = big_raster()
    a, b = big_endpoints(raster)
    ark.plan(raster, a, b, resolution=0.3)  # warm
    ms, result = _median_ms(lambda: ark.plan(raster, a, b, headings=16))
    n = result.grid.n_states
    print(f"\nlarge map ({raster.source}), {BIG_SHAPE[0]} x {BIG_SHAPE[1]} cells at {BIG_RES} m, 16 headings, "
          f"{a[0]:.2f},{a[1]:.2f} -> {b[0]:.2f},{b[1]:.2f}:")
    print(f"  ark: {n} states, {ms:.0f} ms ({', '.join(f'{k} {v:.0f}' for k, v in result.timings_ms.items())}), "
          f"cost {result.cost:.3f} m, {result.certificate.labelled_states} labelled, "
          f"{'checked' if result.checked else 'NOT CHECKED'}")
    print(f"  against York in this run: {ms / york_ms:.1f}x the time (target <= 10x); per lattice state "
          f"{(ms / n) / (york_ms / york_states):.2f}x York's (target <= 2x)")
    mem = rss_per_state(
        "import sys; sys.path.insert(0, '.')\nfrom bench.bench_planner import big_raster\n"
        f"r = big_raster(); a, b = {a!r}, {b!r}; ark.plan(r, a, b, resolution=0.3)",
        "ark.plan(r, a, b, headings=16)")
    print(f"  peak memory: {mem:.1f} bytes per lattice state (resident-set growth during one plan, sampled)")
    for res in (0.09, 0.12):
        best, sp_ms, sp_n = scipy_raster(raster, res, a, b)
        ark_ms, coarse = _median_ms(lambda r=res: ark.plan(raster, a, b, resolution=r, headings=16), runs=3)  # type: ignore[misc]
        same = best == coarse.cost or abs(best - coarse.cost) <= 1e-9 * max(1.0, best)
        agree = "same" if same else f"DIFFERENT (scipy {best})"
        print(f"  at {res} m ({sp_n} states): ark {ark_ms:.0f} ms, scipy {sp_ms:.0f} ms, ratio {sp_ms / ark_ms:.1f}x, "
              f"cost {coarse.cost:.3f} ({agree})")


def main() -> None:
    """Print the comparison, the warm-up, the scaling table and memory per state (``--cases=`` picks parts)."""
    if not MAP.exists():
        print(f"{MAP} is missing: nothing to benchmark")
        return
    world = load_world(MAP)
    if "warmup" in CASES:
        cold, cached = warmup_times()
        print(f"JIT warm-up (excluded below): cold compile {cold:.0f} ms, cached load {cached:.0f} ms "
              "(both include importing ark and two small plans)")
    pipeline(world, 0.05)  # warm this process
    print(f"load average {os.getloadavg()[0]:.1f}; {'least' if SUMMARY is min else 'median'} of {RUNS} runs, "
          f"{'wall' if CLOCK is time.perf_counter else 'CPU'} time")
    york: tuple[float, int] = (0.0, 0)
    if "york" in CASES or "big" in CASES:
        print(f"\n{MAP.name} at 0.05 m, 16 headings, {START} -> {GOAL}:")
        header = (f"{'metric':<10} {'states':>10} {'ark ms':>8} {'(search':>8} {'check)':>7} {'scipy ms':>9} "
                  f"{'ratio':>6}")
        print(header + "  cost")
    for metric in ("shortest", "steps") if "york" in CASES else ("shortest",) if "big" in CASES else ():
        ark_ms, result = _median_ms(lambda m=metric: pipeline(world, 0.05, m))  # type: ignore[misc]
        if metric == "shortest":
            york = (ark_ms, result.grid.n_states)
        if "york" not in CASES:
            print(f"{metric:<10} {result.grid.n_states:>10} {ark_ms:>8.1f} (scipy not run)")
            continue
        runs = [scipy_plan(world, 0.05, metric) for _ in range(3)]
        best = runs[0][0]
        sp_ms = SUMMARY(ms for _, ms in runs)
        agree = "same" if abs(best - result.cost) <= 1e-9 * max(1.0, best) else f"DIFFERENT (scipy {best})"
        print(f"{metric:<10} {result.grid.n_states:>10} {ark_ms:>8.1f} {result.timings_ms['search']:>8.1f} "
              f"{result.timings_ms['check']:>7.1f} {sp_ms:>9.1f} {sp_ms / ark_ms:>5.1f}x  {result.cost:.4f} ({agree}), "
              f"{result.certificate.labelled_states} labelled")
    if "york" in CASES:
        print("  (scipy = ark's grid and weights + build CSR + dijkstra; ark = the whole pipeline, certificate "
              "checked)")
    if "scaling" in CASES:
        print("\nscaling (shortest):")
        print(f"{'resolution':>10} {'states':>10} {'ark ms':>8} {'scipy ms':>9} {'ratio':>6} {'bytes/state':>12}")
        for res in (0.1, 0.05, 0.025):
            ark_ms, result = _median_ms(lambda r=res: pipeline(world, r), runs=3)  # type: ignore[misc]
            _, sp_ms = scipy_plan(world, res, "shortest")
            mem = memory_per_state(world, res)
            print(f"{res:>10} {result.grid.n_states:>10} {ark_ms:>8.1f} {sp_ms:>9.1f} {sp_ms / ark_ms:>5.1f}x "
                  f"{mem:>12.1f}")
    if "big" in CASES:
        big_map(*york)
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")

if __name__ == "__main__":
    main()
