"""``ark sim SCENARIO.json [--plot out.png] [--trace out.csv] [--json]``: run one simulated scenario.

Prints the outcome (GOAL / BLOCKED / timeout), the contacts by class, the simulated time and the distance
driven. Exit 0 when the run reached GOAL without a contact with a sensed obstacle, 1 otherwise (BLOCKED,
timeout or a sensed contact), 2 on a bad scenario or map.
"""

from __future__ import annotations

import argparse
import json
import sys

from ark.cli import gating, wrote
from ark.errors import ArkError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("scenario", metavar="SCENARIO", help="a scenario file (JSON; see ark.sim.scenario)")
    parser.add_argument("--plot", metavar="OUT", help="draw the run (map, planned and actual path, sonar hits)")
    parser.add_argument("--trace", metavar="OUT", help="write the per-cycle trace as CSV")
    parser.add_argument("--duration", type=float, help="override the scenario's duration (seconds)")
    parser.add_argument("--json", action="store_true", help="print the outcome as JSON")
    parser.add_argument("--controller", metavar="MODULE:FACTORY",
                        help="run your own controller: FACTORY(params) -> controller, importable from MODULE")
    gating.add_arguments(parser, guard=True)


def _format_error(exc: ArkError, scenario: str) -> str:
    """``FILE: error: FIELD: message`` for scenarios, the compiler-style report for maps."""
    from ark.cli.check import format_error
    from ark.errors import MapError, ScenarioError

    if isinstance(exc, ScenarioError):
        where = f"{exc.field}: " if exc.field else ""
        return f"{exc.path}: error: {where}{exc.message}"
    if isinstance(exc, MapError):
        return format_error(exc)
    return f"{scenario}: error: {exc}"


def run(args: argparse.Namespace) -> int:
    """Run the scenario and report."""
    from ark.sim.fuzz import controller_option
    from ark.sim.properties import check
    from ark.sim.runner import simulate
    from ark.sim.scenario import load_scenario

    gated = gating.resolve(args, "sim")
    if isinstance(gated, int):
        return gated
    params, verdict = gated
    try:
        factory = controller_option(args.controller, guard=args.guard)
        scenario = load_scenario(args.scenario)
        if args.duration is not None and not args.duration > 0:
            raise ArkError(f"--duration must be positive, got {args.duration}")
        result = simulate(scenario, params, duration=args.duration, controller=factory, unproved=args.unproved)
        written: list[object] = []
        if args.trace:
            result.trace.write(args.trace)
            written.append(args.trace)
        if args.plot:
            from ark.sim.plot import plot_result

            written.append(plot_result(result, args.plot))
    except ArkError as exc:
        print(_format_error(exc, args.scenario), file=sys.stderr)
        return 2
    failures = check(result, ("sensed-contact", "moving-contact", "governor"))
    if args.json:
        print(json.dumps({
            **verdict.as_dict(), "monitor": [str(v) for v in result.violations],
            "outcome": result.outcome, "time": result.time, "distance": result.distance,
            "contacts": result.counts(), "failures": [str(f) for f in failures],
            "trace_sha256": result.trace.digest(),
            "contact_list": [{"time": c.time, "obstacle": c.obstacle, "kind": c.kind, "class": c.cls,
                              "v": c.v} for c in result.contacts],
        }, indent=1))
    else:
        counts = result.counts()
        if not verdict.proved:
            print(f"UNPROVED ({verdict.reason})")
        for v in result.violations:
            print(f"  {v}")
        print(f"{result.outcome} after {result.time:.2f} s, {result.distance:.2f} m driven; contacts: "
              f"{counts['sensed']} sensed, {counts['unsensed']} unsensed, {counts['moving']} moving")
        for c in result.contacts:
            print(f"  contact t={c.time:.2f} s with {c.kind} {c.obstacle!r} ({c.cls}) at v={c.v:.3f} m/s")
        for f in failures:
            print(f"  FAILED {f}")
    wrote(*written, json_mode=args.json)
    return 0 if result.outcome == "GOAL" and not failures else 1
