"""The pymunk simulator: worlds, the simulated robot and its exact sonar cones, scenarios, traces, fuzzing.

One job per module: :mod:`~ark.sim.scenario` (the JSON scenario format), :mod:`~ark.sim.geometry`
(obstacles as primitives), :mod:`~ark.sim.world` (the pymunk space), :mod:`~ark.sim.sonar` (the exact cone
model), :mod:`~ark.sim.robot` (``SimRobot``, the executor's ``Robot`` seam), :mod:`~ark.sim.runner`
(``simulate``), :mod:`~ark.sim.trace`, :mod:`~ark.sim.plot`, :mod:`~ark.sim.properties` (what a run must
satisfy), :mod:`~ark.sim.strategies` (public Hypothesis strategies) and :mod:`~ark.sim.fuzz` (campaigns).
Only this package imports pymunk.
"""

from __future__ import annotations

from ark.sim.properties import check
from ark.sim.runner import Contact, SimResult, simulate
from ark.sim.scenario import Scenario, load_scenario, scenario_from_json, scenario_to_json

__all__ = ["Contact", "Scenario", "SimResult", "check", "load_scenario", "scenario_from_json", "scenario_to_json",
           "simulate"]
