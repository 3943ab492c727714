"""The arithmetic interface of the reactive layer: one definition, two interpretations.

Behaviours, the arbiter and the safety governor are written only against :class:`Ops`, so the very
function that drives the robot on floats also builds z3 formulas about itself.

API
---
``Ops[R, B]`` is a protocol over a *real* type ``R`` and a *boolean* type ``B``:

=====================  ===========================================================================
``const(x)``           lift a Python number (``int``, ``float``, ``Fraction``) to ``R``
``true`` / ``false``   the boolean constants (attributes)
``add(a, b)``          ``a + b``  (also ``sub``, ``mul``, ``neg``)
``div_const(a, c)``    ``a / c`` for a *positive Python constant* ``c`` (keeps z3 terms polynomial)
``lt le gt ge eq``     comparisons, returning ``B``
``min max abs``        ``min(a, b)``, ``max(a, b)``, ``|a|`` (built from ``ite`` on the z3 side)
``min_n max_n``        minimum / maximum of a non-empty sequence (a left fold of ``min``/``max``)
``pick_max(vs, ps)``   ``ps[i]`` for the first ``i`` with the largest ``vs[i]`` (a left fold of ``ite(v > best, ..)``)
``ite(c, a, b)``       if-then-else on reals: ``a`` if ``c`` else ``b``
``ite_bool(c, a, b)``  if-then-else on booleans
``select(c, f, g)``    ``f()`` if ``c`` else ``g()`` for thunks returning a real or a tuple of reals: on floats
                       only the chosen thunk runs (a saving when one branch is costly); on z3 both run
                       and the result is ``If`` (elementwise on tuples), so it means exactly ``ite``
``and_ or_ not_``      boolean connectives (``and_``/``or_`` take any number of arguments)
``sqrt(a)``            the non-negative square root; callers guarantee ``a >= 0``
``symbolic``           ``True`` for the z3 interpretation (attribute)
=====================  ===========================================================================

Python numbers are accepted wherever ``R`` is expected (``Z3Ops`` lifts them), so transitions can mix
parameters and terms freely. Discrete values (behaviour modes) are small ``IntEnum`` members carried
as reals: compare them with ``ops.eq(mode, Mode.X)`` and choose with ``ops.ite``; on floats the member
itself flows through unchanged, on z3 it becomes the rational constant ``int(member)``.

``FloatOps`` (:data:`FLOAT`) is the executed interpretation: its arithmetic and comparisons are the
C functions of :mod:`operator` and the builtins. A third interpretation, ``ark.arbiter.fastpath.TraceOps``,
traces a transition once into straight-line Python with the same operators in the same order (results
bit-identical to ``FLOAT``); the controller runs that generated code by default.

``Z3Ops`` (in :mod:`ark.verify.z3_ops`, also importable from here; z3 is loaded only then) builds z3
real terms. ``Z3Ops.real(name)`` and ``Z3Ops.boolean(name)`` make free variables.
``sqrt(a)`` returns a *fresh* real ``s`` and records the side condition ``s >= 0 and s * s == a`` in
``side_conditions``; a prover must assert ``z3ops.assumptions()`` (all side conditions) together with
its hypotheses, otherwise ``s`` is unconstrained. Use one ``Z3Ops`` per query so the side conditions
belong to that query alone. A Python ``if`` (or ``and``/``or``/``not``/``min``/``max``) on a symbolic
boolean raises ``z3.Z3Exception`` ("Symbolic expressions cannot be cast to concrete Boolean values"):
a transition that branches in Python instead of through ``ops`` fails loudly rather than silently
specialising the formula.

Shipped transitions (each takes the constants ``d = ark.behaviours.common.derive(params, ops)``, built
with the same ops; exact rationals from ``robot.toml`` on z3):

* ``ark.behaviours.escape.step / avoid.step / move.step(state, inputs, d, ops) -> (state', Proposal)``;
* ``ark.arbiter.arbiter.arbitrate(behaviours, states, inputs, d, ops) -> (states', Arbitration)``
  (``Arbitration.winner`` index, ``v``/``omega`` before the governor, ``governed`` after it);
* ``ark.arbiter.governor.govern(v, omega, ranges, d, ops, speed=)``, ``stop_distance(v, d, ops)``,
  ``max_safe_speed(free, d, ops)``; ``ark.behaviours.common.free_distance(ranges, d.ahead_terms, d, ops)``;
* ``ark.plant.step(state, command_v, command_omega, t, k, ops)``: the drive model (``k = plant.constants(p, ops)``);
* ``ark.arbiter.progress.step(state, dist=, stamp=, has_goal=, goal_changed=, escape_started=, no_room=,
  d=, ops=)``: the BLOCKED rule.

``ark.verify.z3_ops.fresh_like(value, z3ops, name)`` turns a concrete state or ``Inputs`` into the same
shape of fresh z3 variables (``bind`` pins them to concrete values, ``evaluate_like`` reads a model back).

``evaluate(term, model)`` turns a z3 term back into a Python ``float``/``bool`` under a model (used by
the test that checks the two interpretations agree).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any, Protocol, TypeVar

__all__ = ["FLOAT", "FloatOps", "Number", "Ops"]

R = TypeVar("R")
B = TypeVar("B")
T = TypeVar("T")

Number = int | float | Fraction


class Ops(Protocol[R, B]):
    """An interpretation of the arithmetic the reactive layer is written in (see the module docstring)."""

    symbolic: bool
    true: B
    false: B

    def const(self, x: Number) -> R:
        """Lift a Python number."""
        ...

    def add(self, a: R | float, b: R | float) -> R:
        """``a + b``."""
        ...

    def sub(self, a: R | float, b: R | float) -> R:
        """``a - b``."""
        ...

    def mul(self, a: R | float, b: R | float) -> R:
        """``a * b``."""
        ...

    def neg(self, a: R | float) -> R:
        """``-a``."""
        ...

    def div_const(self, a: R | float, c: float) -> R:
        """``a / c`` for a positive Python constant ``c``."""
        ...

    def lt(self, a: R | float, b: R | float) -> B:
        """``a < b``."""
        ...

    def le(self, a: R | float, b: R | float) -> B:
        """``a <= b``."""
        ...

    def gt(self, a: R | float, b: R | float) -> B:
        """``a > b``."""
        ...

    def ge(self, a: R | float, b: R | float) -> B:
        """``a >= b``."""
        ...

    def eq(self, a: R | float, b: R | float) -> B:
        """``a == b``."""
        ...

    def min(self, a: R | float, b: R | float) -> R:
        """The smaller of ``a`` and ``b``."""
        ...

    def max(self, a: R | float, b: R | float) -> R:
        """The larger of ``a`` and ``b``."""
        ...

    def min_n(self, values: Sequence[R | float]) -> R:
        """The minimum of a non-empty sequence (the first on ties)."""
        ...

    def max_n(self, values: Sequence[R | float]) -> R:
        """The maximum of a non-empty sequence (the first on ties)."""
        ...

    def pick_max(self, values: Sequence[R | float], payloads: Sequence[R | float]) -> R:
        """``payloads[i]`` for the first ``i`` with the largest ``values[i]`` (equal-length, non-empty)."""
        ...

    def abs(self, a: R | float) -> R:
        """``|a|``."""
        ...

    def ite(self, c: B, a: R | float, b: R | float) -> R:
        """``a`` if ``c`` else ``b`` (reals)."""
        ...

    def ite_bool(self, c: B, a: B, b: B) -> B:
        """``a`` if ``c`` else ``b`` (booleans)."""
        ...

    def select(self, c: B, then: Callable[[], T], otherwise: Callable[[], T]) -> T:
        """``then()`` if ``c`` else ``otherwise()``; thunks return a real or a tuple of reals (see above)."""
        ...

    def and_(self, *args: B) -> B:
        """Conjunction (``true`` for no arguments)."""
        ...

    def or_(self, *args: B) -> B:
        """Disjunction (``false`` for no arguments)."""
        ...

    def not_(self, a: B) -> B:
        """Negation."""
        ...

    def sqrt(self, a: R | float) -> R:
        """The non-negative square root of ``a >= 0``."""
        ...


class FloatOps:
    """The executed interpretation: Python floats and bools.

    The arithmetic and comparisons are the C-level functions of :mod:`operator` and the builtins
    themselves (no Python frame per call): a cycle makes a few hundred of these calls. ``min``/``max``
    return their first argument on ties, like the z3 side's ``If(a <= b, a, b)``.
    """

    symbolic = False
    true = True
    false = False

    const = staticmethod(float)
    add = staticmethod(operator.add)
    sub = staticmethod(operator.sub)
    mul = staticmethod(operator.mul)
    neg = staticmethod(operator.neg)
    div_const = staticmethod(operator.truediv)
    lt = staticmethod(operator.lt)
    le = staticmethod(operator.le)
    gt = staticmethod(operator.gt)
    ge = staticmethod(operator.ge)
    eq = staticmethod(operator.eq)
    min = staticmethod(min)
    max = staticmethod(max)
    abs = staticmethod(abs)
    not_ = staticmethod(operator.not_)

    @staticmethod
    def ite(c: bool, a: float, b: float) -> float:
        """``a`` if ``c`` else ``b``; the chosen value is returned unchanged (a mode stays an enum member)."""
        return a if c else b

    @staticmethod
    def ite_bool(c: bool, a: bool, b: bool) -> bool:
        """``a`` if ``c`` else ``b``."""
        return a if c else b

    @staticmethod
    def select(c: bool, then: Callable[[], T], otherwise: Callable[[], T]) -> T:
        """Run only the chosen thunk."""
        return then() if c else otherwise()

    @staticmethod
    def min_n(values: Sequence[float]) -> float:
        """The minimum of a non-empty sequence: one builtin call for the whole fold."""
        return min(values)

    @staticmethod
    def max_n(values: Sequence[float]) -> float:
        """The maximum of a non-empty sequence."""
        return max(values)

    @staticmethod
    def pick_max(values: Sequence[float], payloads: Sequence[float]) -> float:
        """The payload of the first largest value."""
        return payloads[max(range(len(values)), key=values.__getitem__)]

    @staticmethod
    def and_(*args: bool) -> bool:
        """Conjunction."""
        return all(args)

    @staticmethod
    def or_(*args: bool) -> bool:
        """Disjunction."""
        return any(args)

    @staticmethod
    def sqrt(a: float) -> float:
        """``math.sqrt``; a tiny negative argument from rounding is read as zero."""
        return math.sqrt(a) if a > 0.0 else 0.0


FLOAT = FloatOps()


def __getattr__(name: str) -> Any:
    # the z3 interpretation is loaded on first use, so executing on floats never imports z3
    if name in ("Z3Ops", "evaluate"):
        from ark.verify import z3_ops

        return getattr(z3_ops, name)
    raise AttributeError(f"module 'ark.verify.ops' has no attribute {name!r}")
