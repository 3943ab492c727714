"""The z3 interpretation of :class:`ark.verify.ops.Ops` (see that module's docstring for the API)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any

import z3

from ark.verify.ops import Number

__all__ = ["Z3Ops", "bind", "evaluate", "evaluate_like", "fresh_like"]


def _lift(x: Any) -> Any:
    """A z3 term for ``x``: terms pass through, Python numbers become exact rational constants."""
    if isinstance(x, z3.ExprRef):
        return x
    if isinstance(x, bool):
        return z3.BoolVal(x)
    if isinstance(x, int):  # includes IntEnum modes
        return z3.RealVal(int(x))
    if isinstance(x, Fraction):
        return z3.Q(x.numerator, x.denominator)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise ValueError(f"cannot lift non-finite {x!r} to a z3 real")
        # the shortest decimal that round-trips, so 0.3 becomes 3/10 (what the parameter file says)
        frac = Fraction(repr(x))
        return z3.Q(frac.numerator, frac.denominator)
    raise TypeError(f"cannot lift {type(x).__name__} to a z3 term")


class Z3Ops:
    """The symbolic interpretation: z3 real and boolean terms.

    ``sqrt`` introduces a fresh variable and records its defining side condition in
    ``side_conditions``; :meth:`assumptions` returns their conjunction for a prover to assert.
    """

    symbolic = True

    def __init__(self, prefix: str = "ark") -> None:
        self.prefix = prefix
        self.side_conditions: list[Any] = []
        self.true: Any = z3.BoolVal(True)
        self.false: Any = z3.BoolVal(False)
        self._fresh = 0

    def real(self, name: str) -> Any:
        """A free real variable."""
        return z3.Real(name)

    def boolean(self, name: str) -> Any:
        """A free boolean variable."""
        return z3.Bool(name)

    def assumptions(self) -> Any:
        """The conjunction of every side condition recorded so far (``True`` when there are none)."""
        return z3.And(*self.side_conditions) if self.side_conditions else z3.BoolVal(True)

    def const(self, x: Number) -> Any:
        """An exact rational constant."""
        return _lift(x)

    def add(self, a: Any, b: Any) -> Any:
        """``a + b``."""
        return _lift(a) + _lift(b)

    def sub(self, a: Any, b: Any) -> Any:
        """``a - b``."""
        return _lift(a) - _lift(b)

    def mul(self, a: Any, b: Any) -> Any:
        """``a * b``."""
        return _lift(a) * _lift(b)

    def neg(self, a: Any) -> Any:
        """``-a``."""
        return -_lift(a)

    def div_const(self, a: Any, c: float) -> Any:
        """``a / c`` for a positive Python constant ``c``."""
        if isinstance(c, z3.ExprRef) or not c > 0:
            raise ValueError(f"div_const needs a positive Python constant, got {c!r}")
        return _lift(a) / _lift(c)

    def lt(self, a: Any, b: Any) -> Any:
        """``a < b``."""
        return _lift(a) < _lift(b)

    def le(self, a: Any, b: Any) -> Any:
        """``a <= b``."""
        return _lift(a) <= _lift(b)

    def gt(self, a: Any, b: Any) -> Any:
        """``a > b``."""
        return _lift(a) > _lift(b)

    def ge(self, a: Any, b: Any) -> Any:
        """``a >= b``."""
        return _lift(a) >= _lift(b)

    def eq(self, a: Any, b: Any) -> Any:
        """``a == b``."""
        return _lift(a) == _lift(b)

    def min(self, a: Any, b: Any) -> Any:
        """``ite(a <= b, a, b)``."""
        la, lb = _lift(a), _lift(b)
        return z3.If(la <= lb, la, lb)

    def max(self, a: Any, b: Any) -> Any:
        """``ite(a >= b, a, b)``."""
        la, lb = _lift(a), _lift(b)
        return z3.If(la >= lb, la, lb)

    def min_n(self, values: Sequence[Any]) -> Any:
        """The minimum of a non-empty sequence: a left fold of :meth:`min`."""
        result = _lift(values[0])
        for value in values[1:]:
            result = self.min(result, value)
        return result

    def max_n(self, values: Sequence[Any]) -> Any:
        """The maximum of a non-empty sequence: a left fold of :meth:`max`."""
        result = _lift(values[0])
        for value in values[1:]:
            result = self.max(result, value)
        return result

    def pick_max(self, values: Sequence[Any], payloads: Sequence[Any]) -> Any:
        """``payloads[i]`` for the first largest ``values[i]``: a left fold keeping the best on ``v > best``."""
        best, chosen = _lift(values[0]), _lift(payloads[0])
        for value, payload in zip(values[1:], payloads[1:], strict=True):
            better = _lift(value) > best
            best, chosen = z3.If(better, _lift(value), best), z3.If(better, _lift(payload), chosen)
        return chosen

    def abs(self, a: Any) -> Any:
        """``ite(a >= 0, a, -a)``."""
        la = _lift(a)
        return z3.If(la >= 0, la, -la)

    def ite(self, c: Any, a: Any, b: Any) -> Any:
        """``If(c, a, b)`` on reals."""
        return z3.If(_lift(c), _lift(a), _lift(b))

    def ite_bool(self, c: Any, a: Any, b: Any) -> Any:
        """``If(c, a, b)`` on booleans."""
        return z3.If(_lift(c), _lift(a), _lift(b))

    def select(self, c: Any, then: Callable[[], Any], otherwise: Callable[[], Any]) -> Any:
        """Both thunks run; ``If(c, then(), otherwise())``, elementwise when they return tuples."""
        a, b = then(), otherwise()
        if isinstance(a, tuple):
            return tuple(self.ite(c, x, y) for x, y in zip(a, b, strict=True))
        return self.ite(c, a, b)

    def and_(self, *args: Any) -> Any:
        """``And(*args)``."""
        return z3.And(*[_lift(a) for a in args]) if args else self.true

    def or_(self, *args: Any) -> Any:
        """``Or(*args)``."""
        return z3.Or(*[_lift(a) for a in args]) if args else self.false

    def not_(self, a: Any) -> Any:
        """``Not(a)``."""
        return z3.Not(_lift(a))

    def sqrt(self, a: Any) -> Any:
        """A fresh real ``s`` with the recorded side condition ``s >= 0 and s * s == a``.

        The root of a structurally equal argument (z3 terms are hash-consed) is the same variable, so a proof
        may recompute a shipped function's square root and name the very value the function used.
        """
        arg = _lift(a)
        memo: dict[int, tuple[Any, Any]] = self.__dict__.setdefault("_roots", {})
        known = memo.get(arg.get_id())
        if known is not None:
            return known[1]
        self._fresh += 1
        s = z3.Real(f"{self.prefix}!sqrt{self._fresh}")
        self.side_conditions.append(z3.And(s >= 0, s * s == arg))
        memo[arg.get_id()] = (arg, s)  # the argument is kept alive so that its id is never reused
        return s


def evaluate(term: Any, model: Any) -> float | bool:
    """The value of a z3 term (or a Python number/bool) under ``model``, as a Python float or bool."""
    if isinstance(term, bool):
        return term
    if isinstance(term, int | float | Fraction):
        return float(term)
    value = model.eval(term, model_completion=True)
    if z3.is_true(value):
        return True
    if z3.is_false(value):
        return False
    if z3.is_rational_value(value):
        return float(Fraction(value.numerator_as_long(), value.denominator_as_long()))
    if z3.is_algebraic_value(value):
        return float(Fraction(value.approx(20).as_fraction()))
    raise ValueError(f"term does not evaluate to a constant under the model: {value}")


def _is_named_tuple(value: Any) -> bool:
    return isinstance(value, tuple) and hasattr(value, "_fields")


def fresh_like(value: Any, ops: Z3Ops, name: str) -> Any:
    """A structure shaped like ``value`` (dataclasses, named tuples, tuples, numbers, bools), a fresh variable a leaf.

    Numbers (including ``IntEnum`` modes) become reals, bools become booleans; leaves are named
    ``name.field[i]``. Use it to get a fully symbolic behaviour state or :class:`Inputs` for a query.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.replace(value, **{f.name: fresh_like(getattr(value, f.name), ops, f"{name}.{f.name}")
                                             for f in dataclasses.fields(value) if f.init})
    if _is_named_tuple(value):
        return type(value)(*(fresh_like(getattr(value, f), ops, f"{name}.{f}") for f in value._fields))
    if isinstance(value, tuple):
        return tuple(fresh_like(v, ops, f"{name}[{i}]") for i, v in enumerate(value))
    if isinstance(value, bool):
        return ops.boolean(name)
    if isinstance(value, int | float | Fraction):
        return ops.real(name)
    raise TypeError(f"cannot make a symbolic {type(value).__name__} at {name}")


def bind(symbolic: Any, concrete: Any) -> list[Any]:
    """The equalities that pin every variable of ``symbolic`` (from :func:`fresh_like`) to ``concrete``'s leaves."""
    if dataclasses.is_dataclass(symbolic) and not isinstance(symbolic, type):
        return [eq for f in dataclasses.fields(symbolic) if f.init
                for eq in bind(getattr(symbolic, f.name), getattr(concrete, f.name))]
    if isinstance(symbolic, tuple):
        return [eq for s, c in zip(symbolic, concrete, strict=True) for eq in bind(s, c)]
    if isinstance(symbolic, z3.ExprRef):
        return [symbolic == _lift(concrete)]
    return []


def evaluate_like(symbolic: Any, model: Any) -> Any:
    """``symbolic`` with every leaf evaluated under ``model`` (dataclasses and tuples keep their shape)."""
    if dataclasses.is_dataclass(symbolic) and not isinstance(symbolic, type):
        return dataclasses.replace(symbolic, **{f.name: evaluate_like(getattr(symbolic, f.name), model)
                                                for f in dataclasses.fields(symbolic) if f.init})
    if _is_named_tuple(symbolic):
        return type(symbolic)(*(evaluate_like(s, model) for s in symbolic))
    if isinstance(symbolic, tuple):
        return tuple(evaluate_like(s, model) for s in symbolic)
    return evaluate(symbolic, model)
