"""The trace of a simulated run: one row per control cycle, written as CSV and hashed bit for bit.

Columns: ``t`` (the time the command was sent), the true pose ``x, y, theta``, the base's forward speed
``v``, the command ``cmd_v, cmd_omega``, the winning behaviour, whether the governor clamped, the percept's
``stamp`` and the twelve sonar ranges the controller saw (``r0`` ... ``r11``).
"""

from __future__ import annotations

import csv
import hashlib
import io
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Row", "Trace"]


@dataclass(frozen=True, slots=True)
class Row:
    """One control cycle."""

    t: float
    x: float
    y: float
    theta: float
    v: float
    cmd_v: float
    cmd_omega: float
    winner: str
    clamped: bool
    stamp: float
    ranges: tuple[float, ...]


@dataclass
class Trace:
    """The rows of a run, in time order."""

    rows: list[Row] = field(default_factory=list)
    mark: str = ""  # "UNPROVED: <why>" for a run whose parameters the proofs do not hold for; written first


    def header(self) -> list[str]:
        """The CSV column names."""
        n = len(self.rows[0].ranges) if self.rows else 0
        return ["t", "x", "y", "theta", "v", "cmd_v", "cmd_omega", "winner", "clamped", "stamp"] + [
            f"r{i}" for i in range(n)
        ]

    def to_csv(self) -> str:
        """The trace as CSV text (floats in ``repr`` form, so the file round-trips exactly)."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        if self.mark:
            out.write(f"# {self.mark}\n")
        writer.writerow(self.header())
        for r in self.rows:
            writer.writerow([repr(r.t), repr(r.x), repr(r.y), repr(r.theta), repr(r.v), repr(r.cmd_v),
                             repr(r.cmd_omega), r.winner, int(r.clamped), repr(r.stamp)]
                            + [repr(x) for x in r.ranges])
        return out.getvalue()

    def write(self, path: str | Path) -> Path:
        """Write the CSV to ``path``."""
        target = Path(path)
        target.write_text(self.to_csv(), encoding="utf-8")
        return target

    def digest(self) -> str:
        """SHA-256 of every value's exact bits (two runs agree bit for bit iff their digests match)."""
        h = hashlib.sha256()
        for r in self.rows:
            floats = (r.t, r.x, r.y, r.theta, r.v, r.cmd_v, r.cmd_omega, r.stamp, *r.ranges)
            h.update(",".join(x.hex() for x in floats).encode())
            h.update(f"|{r.winner}|{int(r.clamped)}\n".encode())
        return h.hexdigest()
