"""Shared test doubles for the simulator tests: a behaviour that charges, and a misled governor."""

from __future__ import annotations

from ark.arbiter.controller import ReactiveController
from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal
from ark.params import RobotParams
from ark.verify.ops import Ops


def _charge_init(d: Derived[object], ops: Ops[object, object]) -> tuple[()]:
    return ()


def _charge_step(state: tuple[()], inputs: Inputs[object, object], d: Derived[object],
                 ops: Ops[object, object]) -> tuple[tuple[()], Proposal[object, object]]:
    return state, Proposal(ops.true, d.max_speed, ops.const(0))


CHARGE = Behaviour("charge", _charge_init, _charge_step)  # always full speed ahead


def blind(params: RobotParams) -> ReactiveController:
    """A controller that charges, under a governor that believes the base brakes 100 times harder (and that
    the sonar's blanking distance is negligible, so a reading at the real minimum range still looks like room)."""
    return ReactiveController(params.replace(max_brake=100.0 * params.max_brake, governor_margin=1e-3,
                                             sonar_min_range=params.sonar_min_range / 100.0),
                              behaviours=(CHARGE,))
