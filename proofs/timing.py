"""The timing chain (TIME-1): what the latency bound tau of every safety proof is made of, from ``robot.toml``.

The safety proofs model one cycle as Mitsch et al.'s loop with ``epsilon = tau``: the command decided from a
reading holds for at most ``tau`` after that reading was taken. That is sound only when the reading's age,
the control period and the actuation delay together fit in ``tau``; this obligation checks it on the
exact rationals of ``spec/robot.toml`` (``ark.params.load`` refuses a file that breaks it, PARAM-3).
"""

from __future__ import annotations

import z3

from ark.verify.obligation import Obligation, Query, from_queries
from ark.verify.symbolic import robot


def _chain_queries() -> list[Query]:
    p = robot()
    age, period, delay, tau = (p.exact(f"timing.{k}") for k in
                               ("sensing_age", "control_period", "actuation_delay", "reaction_latency"))
    chain = age + period + delay
    return [
        Query.valid(f"sensing age {age} + control period {period} + actuation delay {delay} = {chain} <= tau = {tau} s",
                    [], z3.BoolVal(chain <= tau)),
        Query.valid("the simulator's reading age (one control period: the ring is published a period after it "
                    f"fires) is within the sensing age ({period} <= {age} s)", [], z3.BoolVal(period <= age)),
    ]


def obligations() -> list[Obligation]:
    """TIME-1."""
    return [from_queries("TIME-1/chain", ["TIME-1"],
                         "sensing age + control period + actuation delay <= reaction latency tau (robot.toml, exact)",
                         "the constants of spec/robot.toml; the robot's clock and the simulator meet them",
                         _chain_queries)]
