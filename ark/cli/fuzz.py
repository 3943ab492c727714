"""``ark fuzz [--examples N] [--workers W] [--seed S] [--scheduler ADDRESS] [--specular] [--controller M:F] [--json]``.

Runs Hypothesis-generated scenarios (``ark.sim.strategies.scenarios``) in parallel processes, or on a Dask
distributed cluster with ``--scheduler tcp://host:8786``; shrunk failures are written to ``--corpus``
(default ``corpus/``) as scenario JSON, replayable with ``ark sim``. ``--controller module:factory`` fuzzes
a controller of your own: ``factory(params)`` builds it (see :func:`ark.sim.fuzz.load_factory`); the
module is looked up from the working folder too, as ``python -m`` would. Prints scenarios, simulated
hours, each outcome (GOAL, BLOCKED, timeout) and contact class with its share and what it means, and the
throughput. Exit 1 on any failure (a sensed contact, a
contact with a person or moving door while moving, a command above the governor's bound), 2 on bad options
(a ``--controller`` that cannot be imported or called among them).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import TYPE_CHECKING

from ark.cli import wrote
from ark.errors import ArkError

if TYPE_CHECKING:
    from ark.sim.fuzz import CampaignResult

__all__ = ["CONTACT_MEANINGS", "OUTCOME_MEANINGS", "add_arguments", "explain", "run"]

# What each outcome and contact class means, printed beside its share so that a rate can be read.
OUTCOME_MEANINGS = {
    "GOAL": "reached every goal",
    "BLOCKED": "said BLOCKED (no progress for blocked_window s): common, as generated walls and shut doors cut "
               "many goals off and no planner goes round them; not a failure",
    "timeout": "neither GOAL nor BLOCKED by the scenario's end (its liveness bound); fails --props liveness",
}
CONTACT_MEANINGS = {
    "sensed": "touched something it had sensed in time: the controller's fault; fails sensed-contact",
    "unsensed": "touched something no sonar saw (or lost to specular reflection): the sensor's limit",
    "moving": "a person or a moving door touched the robot; fails moving-contact unless the robot had stopped",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("--examples", type=int, default=100, help="scenarios to run (default 100)")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--corpus", default="corpus", help="folder for shrunk failures (default corpus/)")
    parser.add_argument("--props", default="sensed-contact,moving-contact,governor",
                        help="comma-separated properties to check (also: liveness)")
    parser.add_argument("--specular", action="store_true", help="turn specular loss on in every scenario")
    parser.add_argument("--controller", metavar="MODULE:FACTORY",
                        help="fuzz your own controller: FACTORY(params) -> controller, importable from MODULE")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def explain(result: CampaignResult) -> str:
    """The campaign's summary: each outcome's share of the runs and each contact class, with what it means."""
    n = result.scenarios
    lines = [f"{n} scenarios, {result.sim_seconds / 3600.0:.3f} simulated hours in {result.wall_seconds:.1f} s "
             f"({result.throughput:.2f} scenarios/s)", f"outcomes (share of the {n} runs):"]
    for outcome, meaning in OUTCOME_MEANINGS.items():
        count = result.outcomes.get(outcome, 0)
        lines.append(f"  {outcome:<8} {count:>5} {count / n if n else 0.0:>5.0%}  {meaning}")
    lines.append("contacts (every touch, by class):")
    for cls, meaning in CONTACT_MEANINGS.items():
        lines.append(f"  {cls:<8} {result.contacts.get(cls, 0):>5}         {meaning}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the campaign and report."""
    from ark.sim.fuzz import load_factory, progress_bar, run_campaign
    from ark.sim.properties import PROPERTIES

    props = tuple(p.strip() for p in args.props.split(",") if p.strip())
    unknown = [p for p in props if p not in PROPERTIES]
    if unknown or not props:
        print(f"ark fuzz: error: unknown properties {unknown} (known: {', '.join(PROPERTIES)})", file=sys.stderr)
        return 2
    if args.controller is not None and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())  # the console script's path does not hold the user's folder
    try:
        factory = load_factory(args.controller) if args.controller is not None else None
    except ArkError as exc:
        print(f"ark fuzz: error: --controller: {exc}", file=sys.stderr)
        return 2
    try:
        result = run_campaign(args.examples, workers=args.workers, seed=args.seed, scheduler=args.scheduler,
                              props=props, corpus=args.corpus, specular=args.specular, controller=factory,
                              progress=None if args.quiet or args.json else progress_bar)
    except (ArkError, OSError) as exc:
        print(f"ark fuzz: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result.to_json(), indent=1))
    else:
        print(explain(result))
        for f, path in zip(result.failures, result.written or [""] * len(result.failures), strict=True):
            print(f"FAILED {'; '.join(f['comment'])}")
            if path:
                wrote(path)
                print(f"  replay: ark sim {path}")
    return 1 if result.failures else 0
