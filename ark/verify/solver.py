"""The solver harness every proof goes through: one fresh z3 solver per query, always with a timeout.

``prove(hypotheses, goal)`` asks whether ``hypotheses => goal`` is valid (it checks that the hypotheses
together with ``not goal`` are unsatisfiable); ``satisfiable(constraints)`` asks for a model (vacuity
checks, counterexample witnesses). Both return a :class:`QueryResult`; z3's ``unknown`` (a timeout
included) is reported as such, and callers treat it as a failure, never as a proof.

The logic is chosen from the terms: floating point present -> z3's default solver (FP theory), a
product of two non-constant real terms -> ``QF_NRA`` (nlsat), otherwise ``QF_LRA``. A division whose
denominator is not a numeral is refused (:class:`SymbolicDivision`): queries must have their
denominators multiplied out, because z3 gives ``x / 0`` an arbitrary value and a proof that leans on it
would be meaningless.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import z3

__all__ = [
    "DEFAULT_TIMEOUT_MS",
    "QueryResult",
    "SymbolicDivision",
    "Verdict",
    "logic_for",
    "prove",
    "satisfiable",
]

DEFAULT_TIMEOUT_MS = 20_000


class SymbolicDivision(ValueError):
    """A query divides by a term that is not a numeral (its denominators were not multiplied out)."""


class Verdict(Enum):
    """What z3 answered."""

    SAT = "sat"
    UNSAT = "unsat"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class QueryResult:
    """One query's answer: the verdict, a model when satisfiable, z3's reason when unknown, the time taken."""

    verdict: Verdict
    model: tuple[tuple[str, str], ...]
    reason: str
    seconds: float
    logic: str

    def model_text(self) -> str:
        """The model as ``name = value`` pairs, sorted by name (empty when there is none)."""
        return ", ".join(f"{k} = {v}" for k, v in self.model)


def _scan(terms: Iterable[Any]) -> tuple[bool, bool, bool]:
    """(uses floating point, uses a non-linear product, uses integers) over the term DAG."""
    has_fp = nonlinear = has_int = False
    seen: set[int] = set()
    stack = list(terms)
    while stack:
        t = stack.pop()
        key = t.get_id()
        if key in seen:
            continue
        seen.add(key)
        sort_kind = t.sort().kind()
        if sort_kind in (z3.Z3_FLOATING_POINT_SORT, z3.Z3_ROUNDING_MODE_SORT):
            has_fp = True
        elif sort_kind == z3.Z3_INT_SORT:
            has_int = True
        if z3.is_app(t):
            kind = t.decl().kind()
            children = t.children()
            if kind == z3.Z3_OP_POWER or (
                kind == z3.Z3_OP_MUL and sum(1 for c in children if not _is_numeral(c)) >= 2
            ):
                nonlinear = True
            elif kind in (z3.Z3_OP_DIV, z3.Z3_OP_IDIV) and not _is_numeral(z3.simplify(children[1])):
                raise SymbolicDivision(f"division by a non-numeral term: {t}")
            stack.extend(children)
        elif z3.is_quantifier(t):
            stack.append(t.body())
    return has_fp, nonlinear, has_int


def _is_numeral(t: Any) -> bool:
    return bool(z3.is_rational_value(t) or z3.is_int_value(t) or z3.is_algebraic_value(t))


def logic_for(terms: Sequence[Any]) -> str:
    """The logic a query over ``terms`` is sent to (``""`` means z3's default solver, for floating point)."""
    has_fp, nonlinear, has_int = _scan(terms)
    if has_fp:
        return ""
    if nonlinear:
        return "QF_NIRA" if has_int else "QF_NRA"
    return "QF_LIRA" if has_int else "QF_LRA"


def _value_text(value: Any) -> str:
    if z3.is_algebraic_value(value):
        return "~" + str(value.as_decimal(9)).rstrip("?")
    if z3.is_rational_value(value):
        num, den = value.numerator_as_long(), value.denominator_as_long()
        if den == 1:
            return str(num)
        text = f"{num}/{den}"
        return f"{text} (~{num / den:.6g})" if len(text) <= 24 else f"~{num / den:.9g}"
    return str(value)


def satisfiable(constraints: Sequence[Any], *, timeout_ms: int = DEFAULT_TIMEOUT_MS) -> QueryResult:
    """Check ``constraints`` together on a fresh solver; a model comes back when they are satisfiable."""
    terms = list(constraints)
    logic = logic_for(terms)
    solver = z3.SolverFor(logic) if logic else z3.Solver()
    solver.set("timeout", int(timeout_ms))
    solver.add(*terms)
    start = time.perf_counter()
    answer = solver.check()
    seconds = time.perf_counter() - start
    if answer == z3.sat:
        model = solver.model()
        pairs = sorted((d.name(), _value_text(model[d])) for d in model.decls() if d.arity() == 0)
        return QueryResult(Verdict.SAT, tuple(pairs), "", seconds, logic or "default")
    if answer == z3.unsat:
        return QueryResult(Verdict.UNSAT, (), "", seconds, logic or "default")
    return QueryResult(Verdict.UNKNOWN, (), solver.reason_unknown(), seconds, logic or "default")


def prove(hypotheses: Sequence[Any], goal: Any, *, timeout_ms: int = DEFAULT_TIMEOUT_MS) -> QueryResult:
    """Is ``And(hypotheses) => goal`` valid? ``UNSAT`` means proved; ``SAT`` carries a counterexample."""
    return satisfiable([*hypotheses, z3.Not(goal)], timeout_ms=timeout_ms)
