"""The fixed-priority subsumption arbiter: a fold over an ordered tuple of behaviours.

Arbitration rule: behaviours are evaluated every cycle in priority order (highest first); the
highest-priority behaviour whose proposal is ``active`` wins; with none active the command is a stop;
the safety governor (:mod:`ark.arbiter.governor`) is applied last, whatever won, given the
base's current speed (``inputs.v``). ``winner`` is the
winning behaviour's index in the priority tuple, or ``len(behaviours)`` for "none". Every behaviour is
stepped every cycle, winner or not, so its state machine keeps watching.

The default priority is :data:`DEFAULT_BEHAVIOURS` (escape > avoid > move); :func:`with_behaviour`
inserts another one (e.g. a door-transit behaviour between avoid and move).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Generic, NamedTuple, TypeVar

from ark.arbiter.governor import Governed, govern
from ark.behaviours.avoid import AVOID
from ark.behaviours.common import Behaviour, Derived, Inputs, Proposal
from ark.behaviours.escape import ESCAPE
from ark.behaviours.move import MOVE
from ark.errors import InvalidArgument
from ark.verify.ops import Ops

__all__ = ["DEFAULT_BEHAVIOURS", "Arbitration", "arbitrate", "initial_states", "with_behaviour"]

R = TypeVar("R")
B = TypeVar("B")

DEFAULT_BEHAVIOURS: tuple[Behaviour, ...] = (ESCAPE, AVOID, MOVE)


class Arbitration(NamedTuple, Generic[R, B]):
    """One cycle's arbitration: every proposal, the winner's index, the winning proposal, the governed command."""

    proposals: tuple[Proposal[R, B], ...]
    winner: R
    v: R
    omega: R
    governed: Governed[R, B]


def with_behaviour(behaviours: Sequence[Behaviour], new: Behaviour, *, after: str) -> tuple[Behaviour, ...]:
    """A priority tuple with ``new`` inserted just below the behaviour named ``after``."""
    names = [b.name for b in behaviours]
    if new.name in names:
        raise InvalidArgument(f"a behaviour named {new.name!r} is already in the priority list")
    if after not in names:
        raise InvalidArgument(f"no behaviour named {after!r} in the priority list {names}")
    k = names.index(after) + 1
    return (*behaviours[:k], new, *behaviours[k:])


def initial_states(behaviours: Sequence[Behaviour], d: Derived[R], ops: Ops[R, B]) -> tuple[Any, ...]:
    """Every behaviour's initial state, in priority order."""
    return tuple(b.init(d, ops) for b in behaviours)


def arbitrate(behaviours: Sequence[Behaviour], states: Sequence[Any], inputs: Inputs[R, B], d: Derived[R],
              ops: Ops[R, B], *, passive: bool = False) -> tuple[tuple[Any, ...], Arbitration[R, B]]:
    """Step every behaviour, pick the highest-priority active proposal (none: stop), then govern it."""
    stepped = [b.step(s, inputs, d, ops) for b, s in zip(behaviours, states, strict=True)]
    new_states = tuple([s for s, _ in stepped])
    proposals = tuple([p for _, p in stepped])
    winner: R = ops.const(len(behaviours))
    v: R = ops.const(0)
    omega: R = ops.const(0)
    # fold from the lowest priority up, so a higher-priority active proposal overrides what is below it
    for index in range(len(proposals) - 1, -1, -1):
        p = proposals[index]
        winner = ops.ite(p.active, ops.const(index), winner)
        v = ops.ite(p.active, p.v, v)
        omega = ops.ite(p.active, p.omega, omega)
    governed = govern(v, omega, inputs.ranges, d, ops, passive=passive, speed=inputs.v)
    return new_states, Arbitration(proposals, winner, v, omega, governed)
