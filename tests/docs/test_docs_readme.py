"""The README's quick start runs as written (so the documentation cannot drift from the API)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_readme_quick_start_runs() -> None:
    """DOC-1: the Quick start block of README.md runs from the repository root and prints a certified plan."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## Quick start", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "README.md has no python block under 'Quick start'"
    done = subprocess.run([sys.executable, "-c", match.group(1)], cwd=REPO, capture_output=True, text=True,
                          timeout=300, env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stderr
    first, *setgoals, last = done.stdout.strip().splitlines()
    assert first.startswith("True ") and "ok=True" in first
    assert setgoals and all(line.startswith("SETGOAL ") for line in setgoals)
    assert last.split()[0] in ("GOAL", "BLOCKED", "timeout")
