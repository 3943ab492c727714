"""ark: certified navigation for mobile robots.

A lattice planner whose every plan carries a checkable certificate, and a reactive controller
(escape > avoid > move, with a safety governor) whose safety is proved with z3 about the very
transition code that runs. Names are imported lazily so ``import ark`` stays cheap.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ark.arbiter.controller import ReactiveController
    from ark.arbiter.guard import guard
    from ark.behaviours.common import Behaviour, Inputs, Proposal
    from ark.errors import ArkError, InvalidArgument, MapError, ParamError
    from ark.executor.loop import ReactiveLoop
    from ark.executor.supervisor import Outcome, Supervisor, SupervisorConfig
    from ark.params import RobotParams
    from ark.planner.acquire import AcquirePlan as AcquirePlan
    from ark.planner.acquire import plan_acquire as plan_acquire
    from ark.planner.api import PlanResult as PlanResult
    from ark.planner.api import plan as plan
    from ark.planner.grid import Grid as Grid
    from ark.robot import Robot
    from ark.sim.runner import SimResult, simulate
    from ark.sim.scenario import Scenario, load_scenario
    from ark.types import Command, Decision, Percept, Pose, Status
    from ark.world.model import World
    from ark.world.parser import load_world, parse_world

__version__ = "0.1.0"

# public name -> module that defines it
_LAZY: dict[str, str] = {
    "ArkError": "ark.errors",
    "InvalidArgument": "ark.errors",
    "MapError": "ark.errors",
    "ParamError": "ark.errors",
    "RobotParams": "ark.params",
    "Robot": "ark.robot",
    "ReactiveLoop": "ark.executor.loop",
    "Supervisor": "ark.executor.supervisor",
    "SupervisorConfig": "ark.executor.supervisor",
    "Outcome": "ark.executor.supervisor",
    "plan": "ark.planner.api",
    "plan_acquire": "ark.planner.acquire",
    "AcquirePlan": "ark.planner.acquire",
    "PlanResult": "ark.planner.api",
    "Grid": "ark.planner.grid",
    "Scenario": "ark.sim.scenario",
    "SimResult": "ark.sim.runner",
    "load_scenario": "ark.sim.scenario",
    "simulate": "ark.sim.runner",
    "ReactiveController": "ark.arbiter.controller",
    "guard": "ark.arbiter.guard",
    "Behaviour": "ark.behaviours.common",
    "Inputs": "ark.behaviours.common",
    "Proposal": "ark.behaviours.common",
    "Command": "ark.types",
    "Decision": "ark.types",
    "Percept": "ark.types",
    "Pose": "ark.types",
    "Status": "ark.types",
    "World": "ark.world.model",
    "load_world": "ark.world.parser",
    "parse_world": "ark.world.parser",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ark' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
