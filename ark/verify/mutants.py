"""The mutant catalogue: seeded faults in the shipped transition code that the proofs must catch.

Each :class:`Mutant` is a context manager factory that patches the code (swaps a function, a constant or a
priority list in the module where the code looks it up) and restores it on exit. Running a mutant re-runs the
obligations it names (their z3 queries are rebuilt from the patched code); the mutant is *killed* when at
least one of them fails on a counterexample, a missing witness or a solver verdict (a failure to build the
obligation, e.g. a patched function with the wrong signature, is no kill). The mutation score is killed /
total; the catalogue's faults are listed in :func:`catalogue`, defined in ``proofs/mutants.py`` next to the
obligations.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from typing import Any

from ark.verify import registry
from ark.verify.obligation import Obligation

__all__ = ["Mutant", "MutantResult", "catalogue", "run_catalogue", "run_mutant", "swap"]


@dataclass(frozen=True)
class Mutant:
    """A seeded fault: ``patch()`` applies it for the duration of a ``with`` block."""

    id: str
    description: str
    patch: Callable[[], AbstractContextManager[None]]
    killers: tuple[str, ...]  # the obligations (IDs) re-run against this mutant


@dataclass(frozen=True)
class MutantResult:
    """Whether the mutant was caught, and by which obligations."""

    mutant: Mutant
    killed_by: list[str]
    seconds: float
    error: str = ""  # the patch could not be applied (the code it targets changed): not a kill

    @property
    def killed(self) -> bool:
        """True when at least one obligation failed on the mutated code."""
        return bool(self.killed_by)


@contextmanager
def swap(target: Any, name: str, replacement: Any) -> Iterator[None]:
    """Set ``target.name = replacement`` for the duration of the block, then restore the original."""
    original = getattr(target, name)
    setattr(target, name, replacement)
    try:
        yield
    finally:
        setattr(target, name, original)


def run_mutant(mutant: Mutant, by_id: dict[str, Obligation], *, stop_early: bool = True) -> MutantResult:
    """Apply the mutant and run its obligations; the original code is restored afterwards."""
    start = time.perf_counter()
    killed_by: list[str] = []
    try:
        patch = mutant.patch()
        patch.__enter__()
    except Exception as exc:  # the target no longer exists: report it, never count it as killed
        return MutantResult(mutant, [], time.perf_counter() - start, f"{type(exc).__name__}: {exc}")
    try:
        for oid in mutant.killers:
            outcome = by_id[oid].run()
            # a mutant that breaks the proof's construction (a TypeError, ...) is not caught by the theorem
            if not outcome.proved and not any(p.name == "build" for p in outcome.failures()):
                killed_by.append(oid)
                if stop_early:
                    break
    finally:
        patch.__exit__(None, None, None)
    return MutantResult(mutant, killed_by, time.perf_counter() - start)


def catalogue() -> list[Mutant]:
    """The mutants defined in ``proofs/mutants.py`` (its ``mutants()`` function)."""
    path = registry.PROOFS_DIR / "mutants.py"
    module = registry.load_module(path)
    found: list[Mutant] = module.mutants()
    return found


def run_catalogue(ids: Sequence[str] = ()) -> list[MutantResult]:
    """Run every mutant (or those in ``ids``) against the obligations it names."""
    by_id = {ob.id: ob for ob in registry.load_obligations()}
    chosen = [m for m in catalogue() if not ids or m.id in ids]
    for m in chosen:
        missing = [k for k in m.killers if k not in by_id]
        if missing:
            raise ValueError(f"mutant {m.id} names unknown obligations {missing}")
    return [run_mutant(m, by_id) for m in chosen]
