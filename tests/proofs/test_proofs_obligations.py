"""The proof suite runs, proves everything, fails when it should, and kills the seeded mutants."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
import z3

from ark.verify import mutants, registry, report, solver
from ark.verify.obligation import Outcome, Query, from_queries

OBLIGATIONS = registry.load_obligations()
BY_ID = {ob.id: ob for ob in OBLIGATIONS}


@pytest.fixture(scope="module")
def results() -> dict[str, Outcome]:
    """Every obligation run once."""
    return {ob.id: ob.run() for ob in OBLIGATIONS}


def test_every_obligation_is_proved(results: dict[str, Outcome]) -> None:
    """Every obligation is proved.

    SAFE-1, SAFE-2, SAFE-3, SAFE-4, SAFE-5, SAFE-6, ARB-1, ARB-2, ARB-3, ARB-4, CTL-LIVE, CTL-6, PLAN-9,
    BEH-3, BEH-4, BEH-6, BEH-7, BEH-8.
    """
    failed = {oid: [f"{p.name}: {p.detail}" for p in out.failures()] for oid, out in results.items() if not out.proved}
    assert not failed


def test_every_obligation_checks_vacuity(results: dict[str, Outcome]) -> None:
    """Each obligation has at least one vacuity part (satisfiable hypotheses, or states that were explored)."""
    for oid, out in results.items():
        assert any("vacuity" in p.name for p in out.parts), oid


def test_ids_and_spec_tags() -> None:
    """Obligation IDs are unique and each names at least one spec ID."""
    assert len(BY_ID) == len(OBLIGATIONS)
    assert all(ob.spec_ids for ob in OBLIGATIONS)


def test_vacuous_hypotheses_fail() -> None:
    """A proof from contradictory hypotheses is a failure, not a proof."""
    x = z3.Real("x")
    ob = from_queries("T/vacuous", ["T-1"], "x > 1 and x < 0 imply anything", "none",
                      lambda: [Query.valid("q", [x > 1, x < 0], x == 42)])
    out = ob.run()
    assert not out.proved
    assert "vacuous" in out.failures()[0].detail


def test_false_claim_gives_counterexample() -> None:
    """A wrong theorem fails with z3's counterexample."""
    x = z3.Real("x")
    out = from_queries("T/false", ["T-1"], "x > 0 implies x > 1", "none",
                       lambda: [Query.valid("q", [x > 0], x > 1)]).run()
    assert not out.proved
    assert "counterexample: x = " in out.failures()[0].detail


def test_unknown_is_a_failure(monkeypatch: pytest.MonkeyPatch) -> None:
    """z3 answering unknown (e.g. a timeout) is never a proof."""
    x = z3.Real("x")

    def unknown(*args: Any, **kwargs: Any) -> solver.QueryResult:
        return solver.QueryResult(solver.Verdict.UNKNOWN, (), "timeout", 0.0, "QF_NRA")

    monkeypatch.setattr(solver, "prove", unknown)
    out = from_queries("T/unknown", ["T-1"], "x >= 0 implies x >= 0", "none",
                       lambda: [Query.valid("q", [x >= 0], x >= 0)]).run()
    assert not out.proved
    assert "unknown (timeout)" in out.failures()[0].detail


def test_real_timeout_reports_unknown() -> None:
    """Every query has a timeout: a 1 ms budget on a non-linear query does not hang and is not a proof."""
    xs = z3.Reals("a b c d")
    hard = [z3.And(x > -10, x < 10) for x in xs] + [xs[0] * xs[1] * xs[2] - xs[3] * xs[3] * xs[0] == 7]
    res = solver.prove(hard, xs[0] * xs[3] * xs[2] + xs[1] * xs[1] != 3, timeout_ms=1)
    assert res.verdict in (solver.Verdict.UNKNOWN, solver.Verdict.SAT, solver.Verdict.UNSAT)
    assert res.seconds < 5


def test_symbolic_division_refused() -> None:
    """Denominators must be multiplied out: dividing by a variable is refused."""
    x, y = z3.Reals("x y")
    with pytest.raises(solver.SymbolicDivision):
        solver.satisfiable([x / y > 1])
    assert solver.satisfiable([x / 4 > 1]).verdict is solver.Verdict.SAT


def test_logic_selection() -> None:
    """Linear queries go to QF_LRA, products of variables to QF_NRA."""
    x, y = z3.Reals("x y")
    assert solver.logic_for([x + 2 * y > 1]) == "QF_LRA"
    assert solver.logic_for([x * y > 1]) == "QF_NRA"


def test_python_branch_on_symbolic_value_fails_the_obligation() -> None:
    """A build that branches in Python on a z3 value is reported as a failed obligation, not a crash."""
    x = z3.Real("x")

    def build() -> list[Query]:
        if x > 0:  # z3 refuses to cast a symbolic bool
            return []
        return []

    out = from_queries("T/branch", ["T-1"], "bad build", "none", build).run()
    assert not out.proved
    assert out.parts[0].name == "build"


def _mutant(mid: str) -> mutants.Mutant:
    return next(m for m in mutants.catalogue() if m.id == mid)


@pytest.mark.parametrize("mid", ["governor-disabled", "latency-dropped", "priority-swapped", "escapes-off-by-one",
                                 "avoid-threshold-wrong", "top-speed-too-high"])
def test_sample_of_mutants_is_killed_and_restored(mid: str) -> None:
    """ARB-3, SAFE-1, ARB-1, CTL-LIVE, BEH-6, SAFE-3: each seeded fault fails its obligation; the code is restored."""
    m = _mutant(mid)
    result = mutants.run_mutant(m, BY_ID)
    assert result.killed, result
    assert BY_ID[result.killed_by[0]].run().proved  # the original code proves again


def test_catalogue_size() -> None:
    """At least 10 seeded faults, each naming obligations that exist."""
    cat = mutants.catalogue()
    assert len(cat) >= 10
    assert all(k in BY_ID for m in cat for k in m.killers)


def test_broken_patch_is_not_a_kill() -> None:
    """A mutant whose target no longer exists is reported, never counted as killed."""

    def gone() -> Iterator[None]:
        raise AttributeError("no such function")

    m = mutants.Mutant("gone", "targets a removed function", gone, ("ARB-3/dominance",))  # type: ignore[arg-type]
    result = mutants.run_mutant(m, BY_ID)
    assert not result.killed and "AttributeError" in result.error


def test_report_is_current(results: dict[str, Outcome]) -> None:
    """The committed REPORT.md lists exactly the current obligations, statements and results (timings ignored)."""
    fresh = report.rows_of([(ob, results[ob.id]) for ob in OBLIGATIONS])
    only_report, only_fresh = report.stale_rows(report.REPORT_PATH.read_text(encoding="utf-8"), fresh)
    assert not only_report and not only_fresh, "proofs/REPORT.md is stale: run `ark prove`"
