"""``ark fuzz [--examples N] [--workers W] [--seed S] [--scheduler ADDRESS] [--specular] [--controller M:F] [--json]``.

Runs Hypothesis-generated scenarios (``ark.sim.strategies.scenarios``) in parallel processes, or on a Dask
distributed cluster with ``--scheduler tcp://host:8786``; shrunk failures are written to ``--corpus``
(default ``corpus/``) as scenario JSON, replayable with ``ark sim``. ``--controller module:factory`` fuzzes
a controller of your own: ``factory(params)`` builds it (see :func:`ark.sim.fuzz.load_factory`); the
module is looked up from the working folder too, as ``python -m`` would. Prints scenarios, simulated
hours, contacts by class, the BLOCKED rate and the throughput. Exit 1 on any failure (a sensed contact, a
contact with a person or moving door while moving, a command above the governor's bound), 2 on bad options
(a ``--controller`` that cannot be imported or called among them).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from ark.errors import ArkError

__all__ = ["add_arguments", "run"]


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
        c = result.contacts
        print(f"{result.scenarios} scenarios, {result.sim_seconds / 3600.0:.3f} simulated hours in "
              f"{result.wall_seconds:.1f} s ({result.throughput:.2f} scenarios/s)")
        print(f"contacts: {c['sensed']} sensed, {c['unsensed']} unsensed, {c['moving']} moving; "
              f"BLOCKED rate {result.blocked_rate:.0%} ({result.outcomes['GOAL']} GOAL, "
              f"{result.outcomes['BLOCKED']} BLOCKED, {result.outcomes['timeout']} timeout)")
        for f, path in zip(result.failures, result.written or [""] * len(result.failures), strict=True):
            print(f"FAILED {'; '.join(f['comment'])}" + (f"\n  replay: ark sim {path}" if path else ""))
    return 1 if result.failures else 0
