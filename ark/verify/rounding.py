"""The float interpretation as z3 sees it: every rounding error is a fresh bounded variable.

:class:`RoundingOps` builds, for the shipped transition code, z3 terms whose possible values include the
exact result of running that code on IEEE-754 binary64 floats with round-to-nearest (the standard model
of floating-point arithmetic): each ``add``/``sub``/``mul``/``div_const``/``sqrt`` returns
``exact * (1 + e)`` (plus ``h`` for products and quotients, which may underflow) with fresh ``e``,
``h`` bounded by ``|e| <= 2**-53`` and ``|h| <= 2**-1074``; constants are the exact rationals of the
floats the executed code uses (``float(x)``); comparisons, ``min``/``max`` and ``ite`` are exact on the
rounded values, as they are on floats. Overflow is excluded by the proofs' hypotheses (all values
stay far below 1e300). A theorem proved over these terms holds for the float execution.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import z3

from ark.verify.ops import Number
from ark.verify.z3_ops import Z3Ops

__all__ = ["UNIT_ROUNDOFF", "BinaryOps", "RoundingOps"]

UNIT_ROUNDOFF = Fraction(1, 2**53)
_TINY = Fraction(1, 2**1074)


class BinaryOps(Z3Ops):
    """Exact real arithmetic on the constants the executed code holds: every constant is ``float(x)`` exactly.

    :class:`Z3Ops` reads a float constant as its shortest decimal (0.3 is 3/10); the executed code holds
    the nearest binary64 value instead. Comparing the float execution with this interpretation isolates
    the rounding of the arithmetic from the (separately proved) choice of constants.
    """

    def const(self, x: Number) -> Any:
        """The exact rational of ``float(x)``."""
        return super().const(Fraction(float(x)))

    def _lift_float(self, a: Any) -> Any:
        return a if isinstance(a, z3.ExprRef) else self.const(a)

    def add(self, a: Any, b: Any) -> Any:
        """``a + b``."""
        return super().add(self._lift_float(a), self._lift_float(b))

    def sub(self, a: Any, b: Any) -> Any:
        """``a - b``."""
        return super().sub(self._lift_float(a), self._lift_float(b))

    def mul(self, a: Any, b: Any) -> Any:
        """``a * b``."""
        return super().mul(self._lift_float(a), self._lift_float(b))

    def lt(self, a: Any, b: Any) -> Any:
        """``a < b``."""
        return super().lt(self._lift_float(a), self._lift_float(b))

    def le(self, a: Any, b: Any) -> Any:
        """``a <= b``."""
        return super().le(self._lift_float(a), self._lift_float(b))

    def gt(self, a: Any, b: Any) -> Any:
        """``a > b``."""
        return super().gt(self._lift_float(a), self._lift_float(b))

    def ge(self, a: Any, b: Any) -> Any:
        """``a >= b``."""
        return super().ge(self._lift_float(a), self._lift_float(b))

    def eq(self, a: Any, b: Any) -> Any:
        """``a == b``."""
        return super().eq(self._lift_float(a), self._lift_float(b))

    def min(self, a: Any, b: Any) -> Any:
        """``min(a, b)``."""
        return super().min(self._lift_float(a), self._lift_float(b))

    def max(self, a: Any, b: Any) -> Any:
        """``max(a, b)``."""
        return super().max(self._lift_float(a), self._lift_float(b))

    def ite(self, c: Any, a: Any, b: Any) -> Any:
        """``If(c, a, b)``."""
        return super().ite(c, self._lift_float(a), self._lift_float(b))


class RoundingOps(BinaryOps):
    """:class:`BinaryOps` with binary64 rounding errors as fresh variables (side conditions bound them)."""

    def __init__(self, prefix: str = "fl") -> None:
        super().__init__(prefix)
        self._errors = 0

    def _round(self, exact: Any, *, underflow: bool) -> Any:
        self._errors += 1
        e = z3.Real(f"{self.prefix}!e{self._errors}")
        u = z3.RealVal(UNIT_ROUNDOFF)
        self.side_conditions.append(z3.And(e >= -u, e <= u))
        result = exact * (1 + e)
        if underflow:
            h = z3.Real(f"{self.prefix}!h{self._errors}")
            t = z3.RealVal(_TINY)
            self.side_conditions.append(z3.And(h >= -t, h <= t))
            result = result + h
        return result

    def add(self, a: Any, b: Any) -> Any:
        """``fl(a + b)``."""
        return self._round(self._lift_float(a) + self._lift_float(b), underflow=False)

    def sub(self, a: Any, b: Any) -> Any:
        """``fl(a - b)``."""
        return self._round(self._lift_float(a) - self._lift_float(b), underflow=False)

    def mul(self, a: Any, b: Any) -> Any:
        """``fl(a * b)``."""
        return self._round(self._lift_float(a) * self._lift_float(b), underflow=True)

    def div_const(self, a: Any, c: float) -> Any:
        """``fl(a / c)`` for a positive constant ``c``."""
        exact = Z3Ops.div_const(self, self._lift_float(a), float(c))
        return self._round(exact, underflow=True)

    def sqrt(self, a: Any) -> Any:
        """``fl(sqrt(a))``: the exact root (a fresh variable, as in :class:`Z3Ops`), rounded."""
        return self._round(Z3Ops.sqrt(self, self._lift_float(a)), underflow=False)
