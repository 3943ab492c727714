"""A third interpretation of the ops: tracing a transition into straight-line Python source.

:class:`TraceOps` runs a transition once on placeholder values; every operation on a placeholder
appends one line of Python (``t7 = (t3 + t5)``, ``t9 = (t7 if t8 else 0.0)``) and every operation on
constants is folded with :data:`ark.verify.ops.FLOAT`'s own semantics. :func:`compile_transition`
wraps the lines in a function that unpacks its arguments into leaves and rebuilds the output, so the
executed code is generated from the very definition the proofs are about, with the interface's call
overhead gone (the generated code uses the same operators in the same order: results are bit-identical
to the float interpretation, which a test checks).

Only dataclasses, named tuples, tuples, ``None``, numbers and bools may appear in the traced arguments
and results, and a transition must branch only through ``ops`` (a placeholder refuses ``bool()`` and
``==`` like a z3 term). When tracing is not possible, :func:`compile_transition` returns ``None`` and the caller keeps
the interpreted path.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any

from ark.verify.ops import FLOAT, Number

__all__ = ["TraceError", "TraceOps", "compile_transition"]


class TraceError(TypeError):
    """A transition did something the tracer cannot express (a Python branch on a traced value, ...)."""


class _Node:
    """A traced value: the Python expression (a local name) that holds it in the generated code."""

    __slots__ = ("code",)

    def __init__(self, code: str) -> None:
        self.code = code

    def __bool__(self) -> bool:
        raise TraceError("a traced value cannot drive a Python branch; use ops.ite / ops.select")

    def __eq__(self, other: object) -> bool:
        raise TraceError("compare traced values with ops.eq")

    __hash__ = object.__hash__


def _const(x: Any) -> bool:
    return not isinstance(x, _Node)


class TraceOps:
    """Ops that record Python source for operations on :class:`_Node` values and fold constants."""

    symbolic = False
    true = True
    false = False

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.globals: dict[str, Any] = {"_sqrt": math.sqrt}
        self._ids: dict[int, str] = {}
        self._count = 0

    # -- code generation helpers ------------------------------------------------------------
    def ref(self, x: Any) -> str:
        """The source text that denotes ``x`` in the generated code."""
        if isinstance(x, _Node):
            return x.code
        if isinstance(x, bool) or x is None:
            return repr(x)
        if type(x) is float and math.isfinite(x):
            return repr(x)
        name = self._ids.get(id(x))
        if name is None:  # enum members, types, non-finite floats: shared by name, identity kept
            name = f"_k{len(self._ids)}"
            self._ids[id(x)] = name
            self.globals[name] = x
        return name

    def _emit(self, expr: str) -> _Node:
        name = f"t{self._count}"
        self._count += 1
        self.lines.append(f"{name} = {expr}")
        return _Node(name)

    def _bin(self, op: str, a: Any, b: Any, folded: Callable[[Any, Any], Any]) -> Any:
        if _const(a) and _const(b):
            return folded(a, b)
        return self._emit(f"({self.ref(a)} {op} {self.ref(b)})")

    # -- the Ops interface ------------------------------------------------------------------
    def const(self, x: Number) -> float:
        """Constants fold to floats, as on the float interpretation."""
        return float(x)

    def add(self, a: Any, b: Any) -> Any:
        """``a + b``."""
        return self._bin("+", a, b, FLOAT.add)

    def sub(self, a: Any, b: Any) -> Any:
        """``a - b``."""
        return self._bin("-", a, b, FLOAT.sub)

    def mul(self, a: Any, b: Any) -> Any:
        """``a * b``."""
        return self._bin("*", a, b, FLOAT.mul)

    def neg(self, a: Any) -> Any:
        """``-a``."""
        return FLOAT.neg(a) if _const(a) else self._emit(f"(-{self.ref(a)})")

    def div_const(self, a: Any, c: float) -> Any:
        """``a / c``."""
        return self._bin("/", a, c, FLOAT.div_const)

    def lt(self, a: Any, b: Any) -> Any:
        """``a < b``."""
        return self._bin("<", a, b, FLOAT.lt)

    def le(self, a: Any, b: Any) -> Any:
        """``a <= b``."""
        return self._bin("<=", a, b, FLOAT.le)

    def gt(self, a: Any, b: Any) -> Any:
        """``a > b``."""
        return self._bin(">", a, b, FLOAT.gt)

    def ge(self, a: Any, b: Any) -> Any:
        """``a >= b``."""
        return self._bin(">=", a, b, FLOAT.ge)

    def eq(self, a: Any, b: Any) -> Any:
        """``a == b``."""
        return self._bin("==", a, b, FLOAT.eq)

    def min(self, a: Any, b: Any) -> Any:
        """Builtin ``min``'s choice (the first on ties), inline."""
        if _const(a) and _const(b):
            return FLOAT.min(a, b)
        ra, rb = self.ref(a), self.ref(b)
        return self._emit(f"({ra} if {ra} <= {rb} else {rb})")

    def max(self, a: Any, b: Any) -> Any:
        """Builtin ``max``'s choice (the first on ties), inline."""
        if _const(a) and _const(b):
            return FLOAT.max(a, b)
        ra, rb = self.ref(a), self.ref(b)
        return self._emit(f"({ra} if {ra} >= {rb} else {rb})")

    def min_n(self, values: Sequence[Any]) -> Any:
        """A left fold of :meth:`min` (what builtin ``min`` of a sequence returns)."""
        result = values[0]
        for value in values[1:]:
            result = self.min(result, value)
        return result

    def max_n(self, values: Sequence[Any]) -> Any:
        """A left fold of :meth:`max`."""
        result = values[0]
        for value in values[1:]:
            result = self.max(result, value)
        return result

    def pick_max(self, values: Sequence[Any], payloads: Sequence[Any]) -> Any:
        """The payload of the first largest value, as a fold of strict comparisons."""
        best, chosen = values[0], payloads[0]
        for value, payload in zip(values[1:], payloads[1:], strict=True):
            better = self.gt(value, best)
            best, chosen = self.ite(better, value, best), self.ite(better, payload, chosen)
        return chosen

    def abs(self, a: Any) -> Any:
        """Builtin ``abs``."""
        return FLOAT.abs(a) if _const(a) else self._emit(f"abs({self.ref(a)})")

    def ite(self, c: Any, a: Any, b: Any) -> Any:
        """``a`` if ``c`` else ``b`` (a constant condition picks at trace time)."""
        if _const(c):
            return a if c else b
        return self._emit(f"({self.ref(a)} if {self.ref(c)} else {self.ref(b)})")

    def ite_bool(self, c: Any, a: Any, b: Any) -> Any:
        """``a`` if ``c`` else ``b`` on booleans."""
        return self.ite(c, a, b)

    def select(self, c: Any, then: Callable[[], Any], otherwise: Callable[[], Any]) -> Any:
        """A constant condition runs one thunk; otherwise both are traced and joined by ``ite``."""
        if _const(c):
            return then() if c else otherwise()
        a, b = then(), otherwise()
        if isinstance(a, tuple):
            return tuple(self.ite(c, x, y) for x, y in zip(a, b, strict=True))
        return self.ite(c, a, b)

    def and_(self, *args: Any) -> Any:
        """Conjunction; constants fold away."""
        if any(_const(a) and not a for a in args):
            return False
        rest = [a for a in args if not _const(a)]
        if not rest:
            return True
        if len(rest) == 1:
            return rest[0]
        return self._emit("(" + " and ".join(self.ref(a) for a in rest) + ")")

    def or_(self, *args: Any) -> Any:
        """Disjunction; constants fold away."""
        if any(_const(a) and a for a in args):
            return True
        rest = [a for a in args if not _const(a)]
        if not rest:
            return False
        if len(rest) == 1:
            return rest[0]
        return self._emit("(" + " or ".join(self.ref(a) for a in rest) + ")")

    def not_(self, a: Any) -> Any:
        """Negation."""
        return (not a) if _const(a) else self._emit(f"(not {self.ref(a)})")

    def sqrt(self, a: Any) -> Any:
        """The float interpretation's guarded square root."""
        if _const(a):
            return FLOAT.sqrt(a)
        ra = self.ref(a)
        return self._emit(f"(_sqrt({ra}) if {ra} > 0.0 else 0.0)")


def _is_named_tuple(value: Any) -> bool:
    return isinstance(value, tuple) and hasattr(value, "_fields")


def _placeholders(value: Any, source: str, ops: TraceOps, lines: list[str], counter: list[int]) -> Any:
    """``value``'s shape with a placeholder per leaf, and the unpacking code that binds the leaves."""
    if isinstance(value, tuple):
        names = []
        for _ in value:
            names.append(f"a{counter[0]}")
            counter[0] += 1
        if names:
            lines.append(f"{', '.join(names)}, = {source}")
        parts = [_placeholders(v, n, ops, lines, counter) for v, n in zip(value, names, strict=True)]
        return type(value)(*parts) if _is_named_tuple(value) else tuple(parts)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = [f.name for f in dataclasses.fields(value) if f.init]
        names = []
        for field in fields:
            names.append(f"a{counter[0]}")
            lines.append(f"a{counter[0]} = {source}.{field}")
            counter[0] += 1
        return dataclasses.replace(value, **{f: _placeholders(getattr(value, f), n, ops, lines, counter)
                                             for f, n in zip(fields, names, strict=True)})
    if value is None:
        return None
    if isinstance(value, bool | int | float | Fraction):
        return _Node(source)
    raise TraceError(f"cannot trace a {type(value).__name__} argument")


def _rebuild(value: Any, ops: TraceOps) -> str:
    """Source text that constructs ``value`` (named tuples by their type, tuples, leaves)."""
    if _is_named_tuple(value):
        return f"{ops.ref(type(value))}({', '.join(_rebuild(v, ops) for v in value)})"
    if isinstance(value, tuple):
        return "(" + "".join(_rebuild(v, ops) + ", " for v in value) + ")"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = [f.name for f in dataclasses.fields(value) if f.init]
        args = ", ".join(f"{name}={_rebuild(getattr(value, name), ops)}" for name in fields)
        return f"{ops.ref(type(value))}({args})"
    if isinstance(value, _Node) or value is None or isinstance(value, bool | int | float | Fraction):
        return ops.ref(value)
    raise TraceError(f"cannot rebuild a {type(value).__name__} result")


def compile_transition(fn: Callable[..., Any], examples: Sequence[Any], name: str = "transition"
                       ) -> Callable[..., Any] | None:
    """Trace ``fn(*args, ops)`` on placeholders shaped like ``examples`` and return the generated function.

    The result takes the same positional arguments (without ``ops``) and returns what ``fn`` returns.
    ``None`` when the transition cannot be traced (see the module docstring).
    """
    ops = TraceOps()
    header: list[str] = []
    counter = [0]
    params = [f"p{i}" for i in range(len(examples))]
    try:
        args = [_placeholders(ex, p, ops, header, counter) for ex, p in zip(examples, params, strict=True)]
        result = fn(*args, ops)
        ret = _rebuild(result, ops)
    except (TraceError, TypeError, ValueError):
        return None
    body = [*header, *ops.lines, f"return {ret}"]
    source = f"def {name}({', '.join(params)}):\n" + "\n".join("    " + line for line in body) + "\n"
    namespace: dict[str, Any] = dict(ops.globals)
    exec(compile(source, f"<ark.arbiter.fastpath:{name}>", "exec"), namespace)  # generated from the trace above
    compiled: Callable[..., Any] = namespace[name]
    compiled.__doc__ = f"Generated from a trace of {getattr(fn, '__qualname__', fn)!s}.\n\n{source}"
    return compiled
