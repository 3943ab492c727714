"""``ark serve --port P (--world MAP | --scenario FILE)``: the reactive layer over the simulator, on TCP.

Runs the reactive controller (escape > avoid > door transit > move, under the governor) over a simulated
robot and serves the line protocol of ``spec/PROTOCOL.md`` (SETPOS, GETPOS, SETGOAL, GETSTAT, GETTIME) on
``--host``:``--port``. Simulated time runs at ``--speed`` times wall time. Prints ``serving on HOST:PORT``
once listening; stops on Ctrl-C (exit 0). Exit 2 on a bad map, scenario, option or a port in use; exit 1
if the reactive loop stops on an error.
"""

from __future__ import annotations

import argparse
import asyncio
import sys

from ark.cli import gating
from ark.errors import ArkError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--world", metavar="MAP", help="a world-language map (.ark) to simulate")
    source.add_argument("--scenario", metavar="FILE", help="a scenario (JSON): map, start, obstacles, people, doors")
    parser.add_argument("--port", type=int, required=True, help="TCP port (0: any free port)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--start", metavar="POSE", help="start: a place or x,y[,theta_deg] (default: the scenario's "
                        "start, or the map's first place)")
    parser.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    parser.add_argument("--idle-timeout", type=float, default=60.0, help="drop clients silent this long (s)")
    parser.add_argument("--controller", metavar="MODULE:FACTORY",
                        help="serve your own controller: FACTORY(params) -> controller, importable from MODULE")
    gating.add_arguments(parser, guard=True)


def run(args: argparse.Namespace) -> int:
    """Serve until interrupted."""
    from ark.executor.server import ReactiveServer, paced
    from ark.executor.simsession import SimSession
    from ark.executor.task import parse_pose, target_pose
    from ark.sim.fuzz import controller_option
    from ark.sim.scenario import load_scenario
    from ark.world.parser import load_world

    gated = gating.resolve(args, "serve")
    if isinstance(gated, int):
        return gated
    params, verdict = gated
    try:
        if not 0 <= args.port < 65536:
            raise ArkError(f"--port must be 0..65535, got {args.port}")
        if not args.speed > 0 or not args.idle_timeout > 0:
            raise ArkError("--speed and --idle-timeout must be positive")
        factory = controller_option(args.controller, guard=args.guard)
        scenario = None
        if args.scenario:
            scenario = load_scenario(args.scenario)
            world = scenario.resolve_world()
        else:
            world = load_world(args.world)
        if args.start:
            start = parse_pose(world, args.start, "--start")
        elif scenario is not None:
            start = target_pose(world, scenario.start, "start")
        elif world.places:
            start = parse_pose(world, world.places[0].name)
        else:
            raise ArkError("the map has no places: give --start x,y[,theta_deg]")
        session = SimSession.create(world, params, start, scenario, unproved=args.unproved,
                                    controller=factory(params) if factory is not None else None)
        server = ReactiveServer(session.loop, host=args.host, port=args.port, idle_timeout=args.idle_timeout,
                                background=paced(session.loop, args.speed))
    except (ArkError, OSError) as exc:
        print(f"ark serve: error: {exc}", file=sys.stderr)
        return 2

    async def main() -> None:
        host, port = await server.start()
        mark = "" if verdict.proved else f" ({verdict.label}: {verdict.reason})"
        print(f"serving on {host}:{port}{mark}", flush=True)
        await server.serve_forever()

    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        return 0
    except OSError as exc:  # e.g. the port is taken
        print(f"ark serve: error: {exc}", file=sys.stderr)
        return 2
    except ArkError as exc:  # the reactive loop stopped on a refused value: report it, do not hang or trace
        print(f"ark serve: the reactive loop stopped: {exc}", file=sys.stderr)
        return 1
    return 0
