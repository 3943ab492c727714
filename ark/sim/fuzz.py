"""Fuzzing campaigns: many Hypothesis-generated scenarios in parallel, failures shrunk into a corpus.

A campaign is cut into chunks; each chunk is one Hypothesis run (its own seed, ``examples`` scenarios)
that stops at its first failing scenario and shrinks it. Chunks run in this process, in a
``multiprocessing`` pool (``workers``), or on a Dask distributed cluster (``scheduler``: ``tcp://host:8786``,
the ``dist`` extra). Shrunk failures are written as scenario JSON, replayable with ``ark sim``.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar, cast

from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed

from ark.errors import InvalidArgument
from ark.params import RobotParams
from ark.sim.properties import Failure, check
from ark.sim.runner import ControllerFactory, simulate
from ark.sim.scenario import Scenario, scenario_to_json
from ark.sim.strategies import scenarios

__all__ = ["DEFAULT_PROPS", "CampaignResult", "ChunkResult", "check_campaign", "chunk_settings", "chunks",
           "load_factory", "map_chunks", "progress_bar", "run_campaign", "run_chunk", "write_failure"]

DEFAULT_PROPS = ("sensed-contact", "moving-contact", "governor")
A = TypeVar("A")
R = TypeVar("R")
CHUNK = 4  # scenarios per Hypothesis run: small, so progress is smooth and a failure shrinks early


class _PropertyFailed(Exception):
    """Raised inside the Hypothesis test when a scenario breaks a property."""


def chunk_settings(examples: int, *, shrink: bool = True) -> settings:
    """The Hypothesis settings of one chunk: ``examples`` examples, no database, no deadline, shrinking or not.

    Shared by every campaign (reactive scenarios here, whole tasks in :mod:`ark.executor.tasks`), so that a chunk
    is reproducible from its seed alone.
    """
    phases = (Phase.generate, Phase.shrink) if shrink else (Phase.generate,)
    return settings(max_examples=examples, database=None, deadline=None, derandomize=False, print_blob=False,
                    suppress_health_check=list(HealthCheck), phases=phases)


@dataclass
class ChunkResult:
    """What one chunk saw: counts over the scenarios before shrinking began, and its shrunk failure."""

    seed: int
    scenarios: int = 0
    sim_seconds: float = 0.0
    contacts: dict[str, int] = field(default_factory=lambda: {"sensed": 0, "unsensed": 0, "moving": 0})
    outcomes: dict[str, int] = field(default_factory=lambda: {"GOAL": 0, "BLOCKED": 0, "timeout": 0})
    failure: dict[str, Any] | None = None  # scenario JSON with the failures in "comment"
    with_sensed: int = 0  # scenarios with at least one sensed contact
    monitor_trips: int = 0  # scenarios in which the assumption monitor stopped the robot


def run_chunk(seed: int, examples: int, props: tuple[str, ...] = DEFAULT_PROPS,
              controller: ControllerFactory | None = None, specular: bool = False,
              params: RobotParams | None = None, unproved: bool = False) -> ChunkResult:
    """One Hypothesis run of ``examples`` scenarios from ``seed``; stops and shrinks at the first failure.

    ``specular`` turns specular loss on in every scenario; ``params``/``unproved`` go to the simulator.
    """
    out = ChunkResult(seed)
    last: list[tuple[Scenario, list[Failure]]] = []

    @hypothesis_seed(seed)
    @chunk_settings(examples)
    @given(scenarios(specular=specular))
    def prop(s: Scenario) -> None:
        r = simulate(s, params, controller=controller, unproved=unproved)
        failures = check(r, props)
        if not last:  # count only what generation saw, not the shrinker's replays
            out.scenarios += 1
            out.with_sensed += 1 if r.counts()["sensed"] else 0
            out.monitor_trips += 1 if r.violations else 0
            out.sim_seconds += r.time
            for k, v in r.counts().items():
                out.contacts[k] += v
            out.outcomes[r.outcome] += 1
        if failures:
            last.append((s, failures))
            raise _PropertyFailed("; ".join(map(str, failures)))

    try:
        prop()
    except _PropertyFailed:
        scenario, failures = last[-1]  # Hypothesis replays the shrunk example last
        data = scenario_to_json(scenario)
        data["comment"] = [str(f) for f in failures]
        out.failure = data
    return out


def _run_chunk_args(args: tuple[int, int, tuple[str, ...], ControllerFactory | None, bool, RobotParams | None,
                                bool]) -> ChunkResult:
    return run_chunk(*args)


@dataclass
class CampaignResult:
    """The whole campaign's summary."""

    scenarios: int
    sim_seconds: float
    wall_seconds: float
    contacts: dict[str, int]
    outcomes: dict[str, int]
    failures: list[dict[str, Any]]
    written: list[str]
    with_sensed: int = 0  # scenarios with at least one sensed contact (before shrinking)
    monitor_trips: int = 0  # scenarios in which the assumption monitor stopped the robot

    @property
    def throughput(self) -> float:
        """Scenarios per wall-clock second."""
        return self.scenarios / self.wall_seconds if self.wall_seconds > 0 else 0.0

    @property
    def blocked_rate(self) -> float:
        """Fraction of scenarios that ended BLOCKED."""
        return self.outcomes["BLOCKED"] / self.scenarios if self.scenarios else 0.0

    def to_json(self) -> dict[str, Any]:
        """Machine-readable summary (``ark fuzz --json``)."""
        return {"scenarios": self.scenarios, "simulated_hours": self.sim_seconds / 3600.0,
                "wall_seconds": self.wall_seconds, "throughput": self.throughput, "contacts": self.contacts,
                "outcomes": self.outcomes, "blocked_rate": self.blocked_rate,
                "failures": [f["comment"] for f in self.failures], "corpus": self.written,
                "scenarios_with_sensed_contact": self.with_sensed, "monitor_trips": self.monitor_trips}


def chunks(examples: int, seed: int, size: int = CHUNK) -> list[tuple[int, int]]:
    """The campaign cut into ``(chunk seed, examples)`` pairs of at most ``size`` examples each."""
    n_chunks = (examples + size - 1) // size
    return [(seed * 1_000_003 + i, min(size, examples - i * size)) for i in range(n_chunks)]


def check_campaign(examples: int, workers: int) -> None:
    """Refuse a campaign size or worker count below one (:class:`ark.errors.InvalidArgument`)."""
    if examples < 1:
        raise InvalidArgument(f"--examples must be at least 1, got {examples}")
    if workers < 1:
        raise InvalidArgument(f"--workers must be at least 1, got {workers}")


def map_chunks(fn: Callable[[A], R], args: list[A], *, workers: int = 1, scheduler: str | None = None) -> Iterator[R]:
    """``fn`` over every chunk's arguments: in this process, in ``workers`` processes, or on a Dask cluster.

    Results come in completion order. ``fn`` and its arguments must be picklable for workers or a scheduler.
    """
    if scheduler is not None:
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise InvalidArgument("--scheduler needs the 'dist' extra (dask[distributed])") from None
        with Client(scheduler, timeout=10) as client:  # type: ignore[no-untyped-call]
            futures = client.map(fn, args, pure=False)
            for future in as_completed(futures):  # type: ignore[no-untyped-call]
                yield future.result()
        return
    if workers <= 1:
        for a in args:
            yield fn(a)
        return
    import multiprocessing

    # fork where there is one: the workers inherit the imported modules and compiled kernels
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    with multiprocessing.get_context(method).Pool(workers) as pool:
        yield from pool.imap_unordered(fn, args)


def load_factory(spec: str) -> ControllerFactory:
    """The controller factory named ``module:factory`` (``module`` importable, ``factory`` possibly dotted).

    The factory is called with the :class:`~ark.params.RobotParams` and returns the controller under test
    (anything with ``setpos``, ``setgoal``, ``getstat`` and ``step``, as :class:`ark.executor.loop.Controller`).
    Raises :class:`ark.errors.InvalidArgument` with the reason when the spec cannot be resolved.
    """
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise InvalidArgument(f"expected MODULE:FACTORY, got {spec!r}")
    import importlib

    try:
        target: object = importlib.import_module(module_name)
    except ImportError as exc:
        raise InvalidArgument(f"cannot import module {module_name!r}: {exc}") from None
    except Exception as exc:  # the user's module raised while importing: report it, do not crash
        raise InvalidArgument(f"importing {module_name!r} failed: {type(exc).__name__}: {exc}") from None
    for part in attr.split("."):
        if not hasattr(target, part):
            raise InvalidArgument(f"module {module_name!r} has no attribute {attr!r}")
        target = getattr(target, part)
    if not callable(target):
        raise InvalidArgument(f"{spec!r} is not callable (a factory takes the robot parameters)")
    return cast(ControllerFactory, target)


def controller_option(spec: str | None, *, guard: bool = False) -> ControllerFactory | None:
    """What ``--controller M:F [--guard]`` asks for: the factory, guarded with ``guard`` (None: the shipped one).

    The module is looked up from the working folder too, as ``python -m`` would.
    """
    if spec is None:
        if guard:
            raise InvalidArgument("--guard needs --controller MODULE:FACTORY (the shipped controller is governed)")
        return None
    import os

    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())  # the console script's path does not hold the user's folder
    factory = load_factory(spec)
    if not guard:
        return factory
    from ark.arbiter.guard import GuardedFactory

    return GuardedFactory(factory)


def write_failure(data: dict[str, Any], corpus: str | Path, *, prefix: str = "") -> Path:
    """Write a failing scenario to ``corpus`` under a name from ``prefix``, its first property and content hash."""
    folder = Path(corpus)
    folder.mkdir(parents=True, exist_ok=True)
    text = json.dumps(data, indent=1, sort_keys=True)
    prop = str(data["comment"][0]).split(":")[0] if data.get("comment") else "failure"
    target = folder / f"{prefix}{prop}-{hashlib.sha256(text.encode()).hexdigest()[:10]}.json"
    target.write_text(text + "\n", encoding="utf-8")
    return target


def run_campaign(examples: int, *, workers: int = 1, seed: int = 0, scheduler: str | None = None,
                 props: tuple[str, ...] = DEFAULT_PROPS, corpus: str | Path | None = "corpus",
                 progress: Callable[[int, int], None] | None = None,
                 controller: ControllerFactory | None = None, specular: bool = False,
                 params: RobotParams | None = None, unproved: bool = False) -> CampaignResult:
    """Run ``examples`` scenarios; write shrunk failures to ``corpus`` (None: do not write).

    ``controller`` builds the controller under test (default: the shipped one); with ``workers`` or a
    ``scheduler`` it must be picklable (a module-level function). ``specular`` turns specular loss on.
    """
    check_campaign(examples, workers)
    jobs = [(s, n, props, controller, specular, params, unproved) for s, n in chunks(examples, seed)]
    started = time.perf_counter()
    total = ChunkResult(seed)
    failures: list[dict[str, Any]] = []
    results = map_chunks(_run_chunk_args, jobs, workers=workers, scheduler=scheduler)
    for done, chunk in enumerate(results, start=1):
        total.scenarios += chunk.scenarios
        total.with_sensed += chunk.with_sensed
        total.monitor_trips += chunk.monitor_trips
        total.sim_seconds += chunk.sim_seconds
        for k, v in chunk.contacts.items():
            total.contacts[k] += v
        for k, v in chunk.outcomes.items():
            total.outcomes[k] += v
        if chunk.failure is not None:
            failures.append(chunk.failure)
        if progress is not None:
            progress(done, len(jobs))
    wall = time.perf_counter() - started
    written = [str(write_failure(f, corpus)) for f in failures] if corpus is not None else []
    return CampaignResult(total.scenarios, total.sim_seconds, wall, total.contacts, total.outcomes, failures, written,
                          total.with_sensed, total.monitor_trips)


def progress_bar(done: int, total: int) -> None:
    """A one-line progress bar on stderr."""
    width = 30
    filled = round(width * done / total) if total else width
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} chunks")
    if done == total:
        sys.stderr.write("\n")
    sys.stderr.flush()
