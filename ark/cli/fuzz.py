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

``--tasks [--static]`` fuzzes whole tasks through the executor instead (:mod:`ark.executor.tasks`) and prints the
table of classes; ``--tasks --replay FILE [--plot OUT]`` judges one task file again. Exit 1 on any
counterexample (a crash, a sensed contact, an unjustified failure, a phantom blockage).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from ark.cli import gating, wrote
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
    gating.add_arguments(parser, guard=True)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    tasks = parser.add_argument_group(
        "whole tasks", "--tasks runs generated navigation tasks through the whole executor (planner, supervisor, "
        "reactive layer, simulator) and judges each against a ground-truth planner: success, justified or "
        "unjustified failure, phantom blockages, contacts by class, time to goal over its lower bound; "
        "counterexamples land in --corpus as task-*.json. Replay one: ark fuzz --tasks --replay "
        "corpus/task-unjustified-0123456789.json [--plot out.png] (ark sim FILE runs its reactive layer only); "
        "see docs/FUZZING.md")
    tasks.add_argument("--tasks", action="store_true", help="fuzz whole tasks instead of the reactive layer")
    tasks.add_argument("--static", action="store_true", help="with --tasks: no people, no door schedules")
    tasks.add_argument("--replay", metavar="FILE", help="with --tasks: run one task file again and judge it")
    tasks.add_argument("--plot", metavar="OUT", help="with --replay: draw the run (.png or .svg)")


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
    from ark.sim.fuzz import controller_option, progress_bar, run_campaign
    from ark.sim.properties import PROPERTIES

    if args.tasks:
        return _run_tasks(args)
    if args.static or args.replay or args.plot:
        print("ark fuzz: error: --static, --replay and --plot go with --tasks", file=sys.stderr)
        return 2
    props = tuple(p.strip() for p in args.props.split(",") if p.strip())
    unknown = [p for p in props if p not in PROPERTIES]
    if unknown or not props:
        print(f"ark fuzz: error: unknown properties {unknown} (known: {', '.join(PROPERTIES)})", file=sys.stderr)
        return 2
    try:
        factory = controller_option(args.controller, guard=args.guard)
    except ArkError as exc:
        print(f"ark fuzz: error: --controller: {exc}", file=sys.stderr)
        return 2
    gated = gating.resolve(args, "fuzz")
    if isinstance(gated, int):
        return gated
    params, verdict = gated
    try:
        result = run_campaign(args.examples, workers=args.workers, seed=args.seed, scheduler=args.scheduler,
                              props=props, corpus=args.corpus, specular=args.specular, controller=factory,
                              progress=None if args.quiet or args.json else progress_bar, params=params,
                              unproved=args.unproved)
    except (ArkError, OSError) as exc:
        print(f"ark fuzz: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({**verdict.as_dict(), "guard": bool(args.guard), **result.to_json()}, indent=1))
    else:
        if not verdict.proved:
            print(f"UNPROVED ({verdict.reason})")
        if args.controller is not None:
            print(f"controller {args.controller}, {'guarded by the proved governor' if args.guard else 'unguarded'}")
        print(explain(result))
        print(f"scenarios with a sensed contact: {result.with_sensed}/{result.scenarios}; "
              f"assumption monitor tripped in {result.monitor_trips}")
        for f, path in zip(result.failures, result.written or [""] * len(result.failures), strict=True):
            print(f"FAILED {'; '.join(f['comment'])}")
            if path:
                wrote(path)
                print(f"  replay: ark sim {path}")
    return 1 if result.failures else 0


def _run_tasks(args: argparse.Namespace) -> int:
    """``ark fuzz --tasks``: a task campaign, or one task replayed with ``--replay``."""
    from ark.executor.tasks import replay_task, run_task_campaign, summary_table
    from ark.sim.fuzz import progress_bar

    if args.controller is not None:
        print("ark fuzz: error: --controller fuzzes the reactive layer; --tasks runs the shipped executor",
              file=sys.stderr)
        return 2
    if args.plot and not args.replay:
        print("ark fuzz: error: --plot draws a replayed task (--replay FILE)", file=sys.stderr)
        return 2
    try:
        if args.replay:
            judgement, run = replay_task(args.replay)
            if args.plot and run is not None:
                from ark.executor.demo import draw_task

                draw_task(run, args.plot)
        else:
            campaign = run_task_campaign(args.examples, workers=args.workers, seed=args.seed,
                                         scheduler=args.scheduler, static=args.static, specular=args.specular,
                                         corpus=args.corpus, progress=None if args.quiet or args.json else progress_bar)
    except (ArkError, OSError) as exc:
        print(f"ark fuzz: error: {exc}", file=sys.stderr)
        return 2
    if args.replay:
        if args.json:
            print(json.dumps(judgement.to_json(), indent=1))
        else:
            print(f"{judgement.verdict.upper()}: {judgement.outcome} ({judgement.reason}); the true world "
                  f"{'has a path' if judgement.path_exists else 'has no path'} ({judgement.oracle}, certificate "
                  f"{judgement.certificate}{'' if judgement.checked else ' NOT checked'})")
            print(f"  {judgement.blockages} blockages, {judgement.phantoms} phantom; {judgement.recoveries} "
                  f"recoveries; contacts {judgement.contacts}; robot time {judgement.robot_time:.1f} s"
                  + (f", {judgement.time_ratio:.2f} x the lower bound" if judgement.time_ratio else ""))
            for note in judgement.notes:
                print(f"  {note}")
        return 1 if judgement.counterexamples else 0
    if args.json:
        print(json.dumps(campaign.to_json(), indent=1))
    else:
        print(summary_table(campaign.to_json()))
        for f, path in zip(campaign.failures, campaign.written or [""] * len(campaign.failures), strict=True):
            replay = f"\n  replay: ark fuzz --tasks --replay {path}" if path else ""
            print(f"COUNTEREXAMPLE {f['comment'][0]}{replay}")
    return 1 if campaign.failures else 0
