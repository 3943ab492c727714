"""Proof obligations: an ID, the spec IDs it discharges, a one-line statement, and how to discharge it.

An obligation is discharged by running it: ``obligation.run() -> Outcome``. Most are built from z3
queries (:func:`from_queries`): each :class:`Query` is either

* ``Query.valid(name, hypotheses, goal)``: proved when ``hypotheses => goal`` is valid; its vacuity check
  requires the hypotheses alone to be satisfiable (a proof from contradictory hypotheses proves nothing);
* ``Query.witness(name, hypotheses, claim)``: proved when z3 finds a model of ``hypotheses and claim`` (a
  counterexample the theorem promises, e.g. a speed above the top speed that collides); the model is shown.
  Its vacuity check is the same satisfiability.

The queries are built lazily, when the obligation runs, from the shipped transition functions under the
z3 interpretation: a mutant that patches the code is therefore seen by the next run. Other obligations
(model checking, randomised oracle comparisons) are built with :func:`from_check` and report
:class:`Part` results themselves. z3 ``unknown``, a timeout and an exception while building are failures.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ark.verify import solver

__all__ = ["Obligation", "Outcome", "Part", "Query", "from_check", "from_queries"]


@dataclass(frozen=True)
class Query:
    """One z3 question of an obligation (see the module docstring for the two kinds)."""

    name: str
    kind: str  # "valid" or "witness"
    hypotheses: tuple[Any, ...]
    goal: Any

    @staticmethod
    def valid(name: str, hypotheses: Sequence[Any], goal: Any) -> Query:
        """``hypotheses => goal`` must be valid, and the hypotheses satisfiable."""
        return Query(name, "valid", tuple(hypotheses), goal)

    @staticmethod
    def witness(name: str, hypotheses: Sequence[Any], claim: Any) -> Query:
        """``hypotheses and claim`` must be satisfiable (z3 returns the witness)."""
        return Query(name, "witness", tuple(hypotheses), claim)


@dataclass(frozen=True)
class Part:
    """The result of one part of an obligation: ``ok``, a short detail, and the time it took."""

    name: str
    ok: bool
    detail: str
    seconds: float = 0.0


@dataclass(frozen=True)
class Outcome:
    """The result of running an obligation: proved iff every part passed."""

    parts: tuple[Part, ...]
    seconds: float

    @property
    def proved(self) -> bool:
        """True when every part passed (and there was at least one)."""
        return bool(self.parts) and all(p.ok for p in self.parts)

    @property
    def result(self) -> str:
        """``proved`` or ``FAILED``."""
        return "proved" if self.proved else "FAILED"

    def failures(self) -> list[Part]:
        """The parts that did not pass."""
        return [p for p in self.parts if not p.ok]


@dataclass(frozen=True)
class Obligation:
    """A named theorem about the shipped code, tagged with the ``spec/SPEC.md`` IDs it discharges."""

    id: str
    spec_ids: tuple[str, ...]
    statement: str
    assumptions: str
    run: Callable[[], Outcome] = field(compare=False, repr=False)
    kind: str = "z3"  # "z3" (queries) or "check" (model checking, oracle comparison)
    cost: float = 1.0  # expected seconds on a fresh checkout: workers take the costliest first (a hint only)


def _run_query(q: Query, timeout_ms: int) -> list[Part]:
    vac = solver.satisfiable(list(q.hypotheses), timeout_ms=timeout_ms)
    if vac.verdict is not solver.Verdict.SAT:
        unsat = vac.verdict is solver.Verdict.UNSAT
        why = "hypotheses unsatisfiable (vacuous)" if unsat else f"vacuity check unknown ({vac.reason})"
        return [Part(f"{q.name} [vacuity]", False, why, vac.seconds)]
    parts = [Part(f"{q.name} [vacuity]", True, "hypotheses satisfiable", vac.seconds)]
    if q.kind == "valid":
        res = solver.prove(list(q.hypotheses), q.goal, timeout_ms=timeout_ms)
        if res.verdict is solver.Verdict.UNSAT:
            parts.append(Part(q.name, True, f"valid ({res.logic})", res.seconds))
        elif res.verdict is solver.Verdict.SAT:
            parts.append(Part(q.name, False, f"counterexample: {res.model_text()}", res.seconds))
        else:
            parts.append(Part(q.name, False, f"z3 unknown ({res.reason})", res.seconds))
    else:
        res = solver.satisfiable([*q.hypotheses, q.goal], timeout_ms=timeout_ms)
        if res.verdict is solver.Verdict.SAT:
            parts.append(Part(q.name, True, f"witness: {res.model_text()}", res.seconds))
        elif res.verdict is solver.Verdict.UNSAT:
            parts.append(Part(q.name, False, "no witness exists", res.seconds))
        else:
            parts.append(Part(q.name, False, f"z3 unknown ({res.reason})", res.seconds))
    return parts


def _guarded(body: Callable[[], list[Part]]) -> Outcome:
    start = time.perf_counter()
    try:
        parts = body()
    except Exception as exc:  # a build error (e.g. a Python `if` on a symbolic value) is a failed proof
        last = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        where = f" at {last.filename}:{last.lineno}" if last else ""
        parts = [Part("build", False, f"{type(exc).__name__}: {exc}{where}")]
    return Outcome(tuple(parts), time.perf_counter() - start)


def from_queries(
    oid: str,
    spec_ids: Sequence[str],
    statement: str,
    assumptions: str,
    build: Callable[[], Sequence[Query]],
    *,
    timeout_ms: int = solver.DEFAULT_TIMEOUT_MS,
    cost: float = 1.0,
) -> Obligation:
    """An obligation discharged by the z3 queries ``build()`` returns (each with its vacuity check)."""

    def body() -> list[Part]:
        queries = build()
        if not queries:
            return [Part("build", False, "no queries")]
        parts: list[Part] = []
        for q in queries:
            parts.extend(_run_query(q, timeout_ms))
        return parts

    return Obligation(oid, tuple(spec_ids), statement, assumptions, lambda: _guarded(body), cost=cost)


def from_check(
    oid: str,
    spec_ids: Sequence[str],
    statement: str,
    assumptions: str,
    check: Callable[[], Sequence[Part]],
    *,
    cost: float = 1.0,
) -> Obligation:
    """An obligation discharged by ``check()`` (model checking, oracle comparison), which reports its parts.

    ``check`` must include its own vacuity part (e.g. that the states it quantifies over were reached).
    """
    return Obligation(oid, tuple(spec_ids), statement, assumptions, lambda: _guarded(lambda: list(check())),
                      "check", cost)
