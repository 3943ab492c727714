"""Task campaigns: whole navigation tasks through the executor, judged against ground truth (``make campaign``).

Run as ``python -m bench.bench_tasks [--static N] [--mixed N] [--workers W] [--seed S] [--shrink-runs K]
[--small]``; ``python -m bench`` runs it at full size. Two campaigns of :func:`ark.executor.tasks.run_task_campaign`:

* **static** (``--static N``, default 1,000 tasks): floor plans with unmodelled boxes, no people, no door
  schedules. Targets: 0 unjustified failures and 0 phantom blockages;
* **mixed** (``--mixed N``, default 500): the same with people and doors that open and close on a schedule.
  Target: at least 98 % SUCCESS among the tasks whose true world has a path;
* everywhere: 0 sensed contacts; the time to goal over its lower bound (the oracle's path at top speed) is
  printed, median and 90th percentile.

The baseline each number is read against is the target it must meet, printed beside it with ``met`` or
``MISSED``; throughput is tasks per wall second over ``--workers`` processes. Shrunk counterexamples go to
``--corpus`` (default ``corpus/``); replay one with ``ark fuzz --tasks --replay FILE``. ``--small`` runs five
tasks of each kind (what the test suite checks).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from ark.executor.tasks import run_task_campaign, summary_table
from ark.sim.fuzz import progress_bar

STATIC, MIXED, SMALL = 1000, 500, 5


def campaigns(static: int, mixed: int, *, workers: int = 1, seed: int = 0, corpus: str | None = "corpus",
              progress: bool = False, max_rooms: int = 3, shrink_runs: int | None = None) -> dict[str, dict[str, Any]]:
    """Run both campaigns (a size of 0 skips one); their summaries (``TaskCampaign.to_json``) by mode."""
    out: dict[str, dict[str, Any]] = {}
    extra: dict[str, Any] = {} if shrink_runs is None else {"shrink_runs": shrink_runs}
    for mode, n in (("static", static), ("mixed", mixed)):
        if n > 0:
            out[mode] = run_task_campaign(n, workers=workers, seed=seed, static=mode == "static", corpus=corpus,
                                          progress=progress_bar if progress else None, max_rooms=max_rooms,
                                          **extra).to_json()
    return out


def targets(docs: dict[str, dict[str, Any]]) -> list[tuple[str, str, bool]]:
    """Each target with the measured value and whether it is met."""
    rows: list[tuple[str, str, bool]] = []
    if "static" in docs:
        s = docs["static"]
        n = s["verdicts"]["unjustified"]
        rows.append(("static: unjustified failures = 0", f"{n} of {s['tasks']}", n == 0))
        w = s["unjustified_within_berth"]
        rows.append(("static: of them with a path the sensing berth fits", f"{w} of {n}", w == 0))
        rows.append(("static: phantom blockages = 0", f"{s['phantom_blockages']} of {s['blockages']}",
                     s["phantom_blockages"] == 0))
        k = s["permanent_phantom_blockages"]
        rows.append(("static: of them kept for good", f"{k} of {s['phantom_blockages']}", k == 0))
    if "mixed" in docs:
        m = docs["mixed"]
        rate = m["success_rate_with_path"]
        rows.append(("mixed: SUCCESS where a path exists >= 98 %",
                     "-" if rate is None else f"{rate:.1%} of {m['with_path']}", rate is not None and rate >= 0.98))
    for mode, d in docs.items():
        rows.append((f"{mode}: sensed contacts = 0", str(d["contacts"]["sensed"]), d["contacts"]["sensed"] == 0))
    return rows


def report(docs: dict[str, dict[str, Any]]) -> str:
    """The tables of both campaigns, then the targets, the time ratios and the throughput side by side."""
    parts = [summary_table(d) for d in docs.values()]
    rows = targets(docs)
    width = max(len(r[0]) for r in rows)
    parts.append("\n".join(f"{name.ljust(width)}  {value:>16}  {'met' if ok else 'MISSED'}"
                           for name, value, ok in rows))
    lines = []
    for mode, d in docs.items():
        r = d["time_ratio"]
        ratio = "-" if r["median"] is None else f"median {r['median']:.2f}, p90 {r['p90']:.2f}"
        lines.append(f"{mode}: time to goal / lower bound {ratio}; {d['throughput']:.2f} tasks/s")
    parts.append("\n".join(lines))
    return "\n\n".join(parts)


def main(argv: list[str] | None = None) -> None:
    """Run the campaigns and print the report (``python -m bench`` calls it with no arguments: full size)."""
    parser = argparse.ArgumentParser(prog="python -m bench.bench_tasks", description=__doc__.split("\n")[0])
    parser.add_argument("--static", type=int, default=STATIC, help=f"static tasks (default {STATIC})")
    parser.add_argument("--mixed", type=int, default=MIXED, help=f"tasks with people and moving doors ({MIXED})")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="worker processes (default: cores)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--corpus", default="corpus", help="folder for shrunk counterexamples (default corpus/)")
    parser.add_argument("--shrink-runs", type=int, help="tasks the shrinker may run per counterexample")
    parser.add_argument("--small", action="store_true", help=f"{SMALL} tasks of each kind")
    args = parser.parse_args([] if argv is None else argv)
    static, mixed = (SMALL, SMALL) if args.small else (args.static, args.mixed)
    print(f"task campaigns: {static} static, {mixed} mixed, {args.workers} workers, seed {args.seed}", flush=True)
    docs = campaigns(static, mixed, workers=args.workers, seed=args.seed, corpus=args.corpus,
                     progress=sys.stderr.isatty(), shrink_runs=args.shrink_runs)
    print(report(docs))


if __name__ == "__main__":
    main(sys.argv[1:])
