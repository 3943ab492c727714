"""``ark run MAP --from A --to B [--connect HOST:PORT]``: the certified executor, in process or remote.

In process, the reactive layer runs over the simulator (``--scenario`` adds its unmodelled obstacles, people
and door schedules; a door the map leaves ``unknown`` is shut in the simulation unless scheduled). With
``--connect`` the supervisor drives an ``ark serve`` over the wire protocol (``--from`` is then sent with
SETPOS; without it the server's GETPOS is the start). Prints the outcome, replans and times (``--json`` for
the full report); ``--log`` writes the event log as JSON lines and, in process, ``--plot`` draws the run.
Exit 0 on SUCCESS, 1 on CANNOT_COMPLETE or FAILED, 2 on bad input. ``--acquire LANDMARK`` replaces ``--to``:
the task "point the camera at LANDMARK" (``ark.cli.acquire``).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ark.cli import gating, wrote
from ark.errors import ArkError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("map", metavar="MAP", help="a world-language map (.ark)")
    parser.add_argument("--from", dest="start", metavar="A", help="start: a place or x,y[,theta_deg]")
    parser.add_argument("--to", dest="goal", metavar="B", help="goal: a place or x,y")
    parser.add_argument("--acquire", metavar="LANDMARK",
                        help="instead of --to: point the camera at this landmark (in process; see docs/ACQUIRE.md)")
    parser.add_argument("--connect", metavar="HOST:PORT", help="drive a remote reactive layer (ark serve)")
    parser.add_argument("--scenario", metavar="FILE", help="in process: simulate this scenario's extras too")
    parser.add_argument("--metric", default="clearance", help="planner metric (default clearance)")
    parser.add_argument("--resolution", type=float, default=0.05, help="planning grid resolution in m")
    parser.add_argument("--sequential", action="store_true", help="no background (concurrent) replanning")
    parser.add_argument("--permanent-blockages", action="store_true",
                        help="blockages never expire (the paper's semantics; default: they expire, docs/LIVENESS.md)")
    parser.add_argument("--sense-ahead", action="store_true",
                        help="map unexplained echoes on the route ahead while driving and replan at once (EXEC-25)")
    parser.add_argument("--time-scale", type=float, default=1.0,
                        help="with --connect: the server's --speed (robot seconds per wall second)")
    parser.add_argument("--timeout", type=float, default=5.0, help="with --connect: seconds to wait for a reply")
    parser.add_argument("--log", metavar="FILE", help="write the event log (JSON lines)")
    parser.add_argument("--plot", metavar="OUT", help="in process: draw the run (.png or .svg), as Figure 8")
    parser.add_argument("--json", action="store_true", help="print the full report as JSON")
    gating.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run the task and report."""
    from ark.executor.client import LinkError, RemoteReactive, parse_address
    from ark.executor.supervisor import Outcome, SupervisorConfig
    from ark.executor.task import TaskRun, parse_pose, run_in_process, run_over, summary
    from ark.world.parser import load_world

    gated = gating.resolve(args, "run")
    if isinstance(gated, int):
        return gated
    params, verdict = gated
    if args.acquire is not None or args.goal is None:
        from ark.cli.acquire import run_acquire_verb

        return run_acquire_verb(args, params)
    try:
        world = load_world(args.map)
        goal = parse_pose(world, args.goal, "--to")
        start = parse_pose(world, args.start, "--from") if args.start else None
        config = SupervisorConfig(concurrent=not args.sequential,
                                  blockages="permanent" if args.permanent_blockages else "transient",
                                  sense_ahead=args.sense_ahead)
        if args.connect and args.plot:
            raise ArkError("--plot draws an in-process run; it cannot be used with --connect")
        if args.connect:
            host, port = parse_address(args.connect)
            with RemoteReactive(host, port, timeout=args.timeout, time_scale=args.time_scale) as link:
                task: TaskRun = run_over(link, world, start, goal, params, metric=args.metric,
                                         resolution=args.resolution, config=config, log_path=args.log)
        else:
            if start is None:
                raise ArkError("--from is needed to run in process")
            scenario = None
            if args.scenario:
                from ark.sim.scenario import load_scenario

                scenario = load_scenario(args.scenario).with_(world=world)
            task = run_in_process(world, start, goal, params, scenario=scenario, metric=args.metric,
                                  resolution=args.resolution, config=config, log_path=args.log,
                                  unproved=args.unproved)
            if args.plot:
                from ark.executor.demo import draw_task

                draw_task(task, args.plot)
    except LinkError as exc:
        print(f"ark run: FAILED: {exc}", file=sys.stderr)
        return 1
    except (ArkError, OSError) as exc:
        print(f"ark run: error: {exc}", file=sys.stderr)
        return 2
    report = {**verdict.as_dict(), **summary(task)}
    if args.json:
        print(json.dumps(report, indent=1))
    else:
        r = task.result
        if not verdict.proved:
            print(f"UNPROVED ({verdict.reason})")
        print(f"{r.outcome.value}: {r.reason}")
        first = report["first_plan"]
        if first is not None and first["ok"]:
            cert = first["certificate"]
            print(f"  plan: {first['length_m']:.2f} m, cost {first['cost']:.3f}, certificate {cert['kind']} "
                  f"({'checked' if cert['checked'] else 'NOT checked'}, {cert['labelled_states']} states)")
        for b in report["blockages"]:
            lasts = "for good" if b["expires_at"] is None else f"until t={b['expires_at']:.1f} s"
            print(f"  replan at t={b['t']:.1f} s ({b['cause']}): blocked {b['door'] or b['kind']}, "
                  f"{b['cells_removed']} cells removed, {lasts}; evidence: {_evidence(b)}")
        for rec in report["recoveries"]:
            print(f"  recovery at t={rec['t']:.1f} s ({rec['cause']}): {rec['kind']}, stall {rec['count']} here")
        print(f"  {len(r.replans)} replans, {len(r.recoveries)} recoveries (bound {r.replan_bound}), "
              f"robot time {r.robot_time:.1f} s, wall time {r.wall_time:.2f} s")
        if report["time_ratio"] is not None:
            print(f"  time to goal {r.robot_time:.1f} s = {report['time_ratio']:.2f} x the lower bound "
                  f"{report['time_lower_bound_s']:.1f} s (planned length / max speed)")
    wrote(*(p for p in (args.log, args.plot) if p), json_mode=args.json)
    return 0 if task.result.outcome is Outcome.SUCCESS else 1


def _evidence(blockage: dict[str, Any]) -> str:
    if blockage["kind"] == "stalls":
        return f"{blockage['stalls']} stalls here"
    return ", ".join(f"{e['range']:.2f} m at {e['bearing_deg']:.0f} deg (map {e['map_range']:.2f} m)"
                     for e in blockage["evidence"][:3]) + (" ..." if len(blockage["evidence"]) > 3 else "")
