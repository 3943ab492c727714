"""World checks at scale: the sweep-line polygon check against the pairwise one, and lossless saves.

Run as ``python -m bench.bench_world``. Prints, side by side in one run:

* the time to check a simple polygon of 2,000, 8,000 and 20,000 vertices (a star with alternating radii,
  and a comb, whose teeth keep many edges on the sweep line at once) by ``polygon_defect`` (Shamos-Hoey
  sweep) and by the baseline ``polygon_defect_pairwise`` (every pair of edges, the check it replaced), and
  their ratio; the pairwise check is timed at the smallest size (and up to ``PAIRWISE_MAX`` vertices) and
  extrapolated (n^2) beyond, since at 20,000 vertices it runs for minutes;
* for every bundled map, whether a save of the unchanged map through the editor writes nothing, and the
  byte size of the file after one edited item, against the canonical printer's size (the old save).
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from ark.world.model import Point
from ark.world.validate import polygon_defect, polygon_defect_pairwise

ROOT = Path(__file__).resolve().parents[1]
SIZES = (2000, 8000, 20000)
PAIRWISE_MAX = 2000


def star(n: int) -> tuple[Point, ...]:
    """A simple star-shaped polygon of ``n`` vertices with alternating radii 1 and 1.3."""
    return tuple(
        (math.cos(2 * math.pi * i / n) * (1 + 0.3 * (i % 2)), math.sin(2 * math.pi * i / n) * (1 + 0.3 * (i % 2)))
        for i in range(n)
    )


def comb(n: int) -> tuple[Point, ...]:
    """A simple comb of about ``n`` vertices: ``n // 4`` tall teeth standing on a base."""
    teeth = max(1, n // 4)
    points: list[Point] = []
    for t in range(teeth):
        x = 2.0 * t
        points += [(x, 0.0), (x, 10.0), (x + 1.0, 10.0), (x + 1.0, 1.0)]
    points += [(2.0 * teeth, 1.0), (2.0 * teeth, -1.0), (0.0, -1.0)]
    return tuple(points)


def _best(fn: Callable[[], object], repeat: int = 3) -> tuple[float, float]:
    """Best wall and CPU seconds of ``repeat`` runs (CPU time is what a loaded shared machine distorts least)."""
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(wall), min(cpu)


def polygons() -> None:
    """Print sweep vs pairwise times per polygon size."""
    print(f"{'shape':6} {'vertices':>8} {'sweep s':>9} {'sweep cpu s':>12} {'pairwise cpu s':>15} {'ratio':>8}")
    for name, make in (("star", star), ("comb", comb)):
        base_n = 0
        base_t = 0.0
        for n in SIZES:
            poly = make(n)
            assert polygon_defect(poly) is None, f"{name} {n} must be simple"
            sweep, sweep_cpu = _best(lambda poly=poly: polygon_defect(poly))
            if base_n == 0 or len(poly) <= PAIRWISE_MAX:
                pairwise = _best(lambda poly=poly: polygon_defect_pairwise(poly), repeat=1)[1]
                base_n, base_t = len(poly), pairwise
                note = ""
            else:
                pairwise = base_t * (len(poly) / base_n) ** 2
                note = " (extrapolated n^2)"
            print(f"{name:6} {len(poly):8d} {sweep:9.3f} {sweep_cpu:12.3f} {pairwise:15.2f} "
                  f"{pairwise / sweep_cpu:7.0f}x{note}")


def saves() -> None:
    """Print, per bundled map, whether an unchanged save is a no-op and the size after one edit."""
    from ark.editor.api import MapDocument
    from ark.world.jsonio import world_to_json
    from ark.world.parser import parse_world
    from ark.world.printer import print_world

    print(f"{'map':28} {'bytes':>7} {'unchanged save':>15} {'after 1 edit':>13} {'canonical':>10}")
    for path in sorted((ROOT / "maps").glob("*.ark")):
        original = path.read_bytes()
        with tempfile.TemporaryDirectory() as folder:
            copy = Path(folder) / path.name
            copy.write_bytes(original)
            doc = MapDocument(copy, planner=None)
            world = parse_world(original.decode("utf-8"))
            reply = doc.save({"world": world_to_json(world)})
            same = reply.body.get("unchanged") is True and copy.read_bytes() == original
            data = world_to_json(world)
            edited = "-"
            for kind in ("places", "obstacles", "doors", "landmarks", "regions"):
                if data[kind]:
                    data[kind] = data[kind][1:]
                    doc.save({"world": data})
                    edited = str(len(copy.read_bytes()))
                    break
            canonical = len(print_world(world).encode("utf-8"))
        verdict = "byte-identical" if same else "CHANGED"
        print(f"{path.name:28} {len(original):7d} {verdict:>15} {edited:>13} {canonical:10d}")


def main() -> None:
    """Run both benchmarks."""
    polygons()
    print()
    saves()


if __name__ == "__main__":
    main()
