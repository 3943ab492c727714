"""``ark run MAP --from A --acquire LANDMARK``: drive until the camera has the landmark in view, or prove it cannot.

Runs in process over the simulator (``--scenario`` adds unmodelled obstacles, people and door schedules). Prints
the outcome, the landmark, the pose the camera looked from, the pan and tilt and the robot time, and the plan's
certificate (for CANNOT_COMPLETE, the checked proof that no acquiring pose can be reached); ``--json`` prints the
report as JSON, ``--plot`` draws the run with the camera's frustum. Exit 0 SUCCESS, 1 CANNOT_COMPLETE or FAILED,
2 bad input (an unknown landmark lists the known ones).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import TYPE_CHECKING

from ark.errors import ArkError

if TYPE_CHECKING:
    from ark.params import RobotParams

__all__ = ["run_acquire_verb"]


def run_acquire_verb(args: argparse.Namespace, params: RobotParams | None = None) -> int:
    """The acquisition form of ``ark run``."""
    from ark.executor.acquire import run_acquire
    from ark.executor.supervisor import Outcome, SupervisorConfig
    from ark.executor.task import parse_pose
    from ark.params import load
    from ark.world.parser import load_world
    from ark.world.visibility import find_landmark

    try:
        if args.acquire is None:
            raise ArkError("give --to B (a place) or --acquire LANDMARK")
        if args.goal is not None:
            raise ArkError("--to and --acquire are alternatives: give one")
        if args.connect:
            raise ArkError("--acquire runs in process (the camera is simulated); it cannot be used with --connect")
        if not args.start:
            raise ArkError("--from is needed to run in process")
        params = load() if params is None else params
        world = load_world(args.map)
        find_landmark(world, args.acquire)
        start = parse_pose(world, args.start, "--from")
        scenario = None
        if args.scenario:
            from ark.sim.scenario import load_scenario

            scenario = load_scenario(args.scenario).with_(world=world)
        report, session = run_acquire(world, start, args.acquire, params, scenario=scenario, metric=args.metric,
                                      resolution=args.resolution,
                                      config=SupervisorConfig(concurrent=not args.sequential), log_path=args.log)
        if args.plot:
            from ark.executor.acquire_demo import draw_acquire

            draw_acquire(world, report, session, args.plot)
    except (ArkError, OSError) as exc:
        print(f"ark run: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report.to_json(), indent=1))
    else:
        print(f"{report.outcome.value}: {report.reason}")
        if report.pose is not None and report.pan is not None and report.tilt is not None:
            print(f"  landmark {report.landmark} acquired from ({report.pose.x:.2f}, {report.pose.y:.2f}, "
                  f"{report.pose.theta_deg:.1f} deg), pan {math.degrees(report.pan):.1f} deg, "
                  f"tilt {math.degrees(report.tilt):.1f} deg, at t = {report.time_s:.1f} s")
        plan = report.plan
        if plan is not None:
            cert = plan.certificate
            print(f"  certificate {cert.kind} ({'checked' if plan.checked else 'NOT checked'}, "
                  f"{cert.labelled_states} states)")
        print(f"  {len(report.rounds)} rounds, {sum(len(r.replans) for r in report.rounds)} replans")
    return 0 if report.outcome is Outcome.SUCCESS else 1
