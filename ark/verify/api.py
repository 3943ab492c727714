"""Proving obligations from Python: :func:`prove_all` for a set of robot parameters.

``prove_all(params)`` runs every obligation of ``proofs/`` (or those named in ``only``) against ``params``
(default: the bundled ``spec/robot.toml``) and returns each one's :class:`~ark.verify.obligation.Outcome`
keyed by obligation ID. A caller that gates a run on the proofs (e.g. refusing parameters no proof covers)
needs nothing else: ``all(o.proved for o in prove_all(p).values())``, or the failing IDs from
:func:`failed`. Obligations read the robot through :func:`ark.verify.symbolic.robot`, which is pointed at
``params`` for the duration of the call (and restored afterwards, also on error).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager

from ark.params import RobotParams
from ark.verify import registry, symbolic
from ark.verify.obligation import Obligation, Outcome

__all__ = ["default_jobs", "failed", "prove_all", "robot_params", "run_obligations", "select"]


@contextmanager
def robot_params(params: RobotParams | None) -> Iterator[None]:
    """Make the obligations reason about ``params`` (``None``: leave the bundled robot) within the block."""
    if params is None:
        yield
        return
    saved = list(symbolic._ROBOT)
    symbolic._ROBOT[:] = [params]
    try:
        yield
    finally:
        symbolic._ROBOT[:] = saved


def select(obligations: Sequence[Obligation], only: Sequence[str]) -> list[Obligation]:
    """The obligations whose ID, or one of whose spec IDs, is in ``only`` (all when ``only`` is empty)."""
    if not only:
        return list(obligations)
    return [ob for ob in obligations if ob.id in only or any(s in only for s in ob.spec_ids)]


def default_jobs() -> int:
    """Worker processes for a run: two where the machine has them (obligations are independent)."""
    return max(1, min(2, os.cpu_count() or 1))


def _run_one(oid: str) -> Outcome:
    # a forked worker sees the parent's loaded (and, under a mutant or other parameters, patched) modules
    return next(ob for ob in registry.load_obligations() if ob.id == oid).run()


def run_obligations(obligations: Sequence[Obligation], *, jobs: int = 1,
                    on_result: Callable[[int, Outcome], None] | None = None) -> list[Outcome]:
    """Each obligation's outcome, in order; with ``jobs > 1`` in that many forked worker processes.

    ``on_result(index, outcome)`` hears of each outcome as soon as it is known (in completion order when
    there are workers). The workers take the costliest obligations first (``Obligation.cost``: the one that
    compiles the planner's kernels on a fresh checkout, the model checks), so that the short z3 queries fill
    the other worker instead of one worker being left with a long one at the end.
    """
    if jobs <= 1 or len(obligations) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        outcomes = []
        for i, ob in enumerate(obligations):
            outcomes.append(ob.run())
            if on_result is not None:
                on_result(i, outcomes[-1])
        return outcomes
    order = sorted(range(len(obligations)), key=lambda i: -obligations[i].cost)
    found: dict[int, Outcome] = {}
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("fork")) as pool:
        pending = {pool.submit(_run_one, obligations[i].id): i for i in order}
        for future in as_completed(pending):
            found[pending[future]] = future.result()
            if on_result is not None:
                on_result(pending[future], found[pending[future]])
    return [found[i] for i in range(len(obligations))]


def prove_all(params: RobotParams | None = None, *, only: Sequence[str] = (), jobs: int = 1) -> dict[str, Outcome]:
    """Every obligation's outcome for ``params``, keyed by obligation ID, in registry order."""
    with robot_params(params):
        chosen = select(registry.load_obligations(), only)
        return dict(zip([ob.id for ob in chosen], run_obligations(chosen, jobs=jobs), strict=True))


def failed(outcomes: dict[str, Outcome]) -> list[str]:
    """The IDs of the obligations that were not proved."""
    return [oid for oid, out in outcomes.items() if not out.proved]
