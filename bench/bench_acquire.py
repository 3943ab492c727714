"""Acquisition campaign: every landmark of ``maps/industrial-bay.ark`` from several start places, over the simulator.

Run as ``python -m bench.bench_acquire [START ...]`` (default BayCentre, LoadingAnnex, ToolCrib). For each
(start, landmark) prints the outcome, the rounds, the replans, the robot time and the planner's certificate, then the
totals: SUCCESS (the simulator confirmed the view), CANNOT_COMPLETE with a checked certificate (justified), and any
other ending (unjustified), against the ground truth: ``ark.plan_acquire`` on the true world, where a door the map
leaves ``unknown`` is shut (as the simulator has it; the robot is not told).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections import Counter
from pathlib import Path

import ark
from ark.executor.acquire import run_acquire
from ark.params import load
from ark.types import Pose
from ark.world.parser import load_world

MAP = Path(__file__).resolve().parents[1] / "maps" / "industrial-bay.ark"


def main(starts: list[str]) -> None:
    """Run the campaign and print the table."""
    world = load_world(MAP)
    true_world = dataclasses.replace(world, doors=tuple(
        dataclasses.replace(d, state="closed") if d.state == "unknown" else d for d in world.doors))
    params = load()
    totals: Counter[str] = Counter()
    print(f"{'start':>13} {'landmark':>14} {'truth':>7} {'outcome':>16} {'rounds':>6} {'replans':>7} {'t s':>6} "
          f"{'wall s':>6}")
    for name in starts:
        place = world.place(name)
        for lm in world.landmarks:
            truth = ark.plan_acquire(true_world, name, lm.name, resolution=0.1, metric="clearance")
            t = time.perf_counter()
            report, _ = run_acquire(world, Pose(place.x, place.y, 0.0), lm.name, params, resolution=0.1)
            doc = report.to_json()
            justified = report.outcome.value == ("SUCCESS" if truth.ok else "CANNOT_COMPLETE")
            if report.outcome.value == "CANNOT_COMPLETE":
                justified = justified and bool(doc["certificate"] and doc["certificate"]["checked"])
            totals[f"{report.outcome.value} ({'justified' if justified else 'UNJUSTIFIED'})"] += 1
            print(f"{name:>13} {lm.name:>14} {'can' if truth.ok else 'cannot':>7} {report.outcome.value:>16} "
                  f"{doc['rounds']:>6} {doc['replans']:>7} {doc['time_s']:>6.1f} {time.perf_counter() - t:>6.1f}")
    print(", ".join(f"{k}: {v}" for k, v in sorted(totals.items())), f"of {sum(totals.values())} runs")


if __name__ == "__main__":  # pragma: no cover
    main(sys.argv[1:] or ["BayCentre", "LoadingAnnex", "ToolCrib"])
