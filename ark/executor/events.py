"""The supervisor's event log: plans, subgoals, statuses and replans, with times, as JSON lines.

Each event is one JSON object per line with at least ``kind``, ``t`` (robot time in seconds, the clock of the
reactive layer) and ``wall`` (seconds of wall time since the log was opened). Poses are written as
``[x, y, theta_deg]``. The supervisor's kinds: ``plan`` (ok, reason, cost, length, certificate, planning time),
``subgoals`` (the list sent), ``subgoal`` (a subgoal passed), ``status`` (GETSTAT changed), ``failure``
(BLOCKED or a segment timeout), ``replan`` (cause, blockage, cells removed, latency, whether the background
plan was used), ``link_lost`` / ``link_refused`` and ``done`` (outcome, replans, bound, times).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

from ark.types import Pose

__all__ = ["EventLog", "pose_json", "read_events"]


def pose_json(pose: Pose) -> list[float]:
    """A pose as the log writes it: ``[x, y, theta_deg]``, rounded to a micrometre / microdegree."""
    return [round(pose.x, 6), round(pose.y, 6), round(math.degrees(pose.theta), 6)]


def _jsonable(value: Any) -> Any:
    if isinstance(value, Pose):
        return pose_json(value)
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if hasattr(value, "value") and hasattr(value, "name"):  # enums
        return value.value
    return value


class EventLog:
    """An append-only log of events, kept in memory and, if ``path`` is given, written line by line."""

    def __init__(self, path: str | Path | None = None, *, wall_clock: Callable[[], float] = time.monotonic) -> None:
        self.events: list[dict[str, Any]] = []
        self._wall_clock = wall_clock
        self._t0 = wall_clock()
        self._file: IO[str] | None = None
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            self._file = open(path, "w", encoding="utf-8")  # noqa: SIM115 - closed by close()

    def emit(self, kind: str, t: float, **fields: Any) -> dict[str, Any]:
        """Record one event of ``kind`` at robot time ``t``; returns the event as logged."""
        event: dict[str, Any] = {"kind": kind, "t": round(t, 6), "wall": round(self._wall_clock() - self._t0, 6)}
        event.update({k: _jsonable(v) for k, v in fields.items()})
        self.events.append(event)
        if self._file is not None:
            self._file.write(json.dumps(event, sort_keys=False) + "\n")
            self._file.flush()
        return event

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        """The events of one kind, in order."""
        return [e for e in self.events if e["kind"] == kind]

    def close(self) -> None:
        """Close the file, if any; the in-memory events stay."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self) -> EventLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_events(path: str | Path) -> list[dict[str, Any]]:
    """Read a JSON-lines event log back."""
    lines: Iterable[str] = Path(path).read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines if line.strip()]
