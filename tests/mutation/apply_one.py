"""Apply one mutmut mutant by hand to a scratch copy of the tree and run the given tests there.

``python tests/mutation/apply_one.py MUTANT TEST...`` (from the tree's root, after a ``mutmut run`` has made
``mutants/``) prints ``KILLED`` or ``SURVIVED``: how each killer test in ``proofs/MUTATION.md`` was shown to
kill its mutant without a second mutmut run. The mutant's diff (``mutmut show``) is placed in the function it
belongs to, keeping the file's indentation.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COPIED = ["ark", "tests", "spec", "proofs", "maps", "scenarios", "examples", "pyproject.toml"]


def _diff(name: str) -> tuple[str, list[str], list[str]]:
    shown = subprocess.run([sys.executable, "-m", "mutmut", "show", name], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.splitlines()
    path = next(line[4:] for line in shown if line.startswith("--- "))
    body = [line for line in shown if not line.startswith(("---", "+++", "@@", "#"))]
    minus = [line[1:] for line in body if line.startswith("-")]
    return path, minus, [line[1:] for line in body if line.startswith("+")]


def _apply(tree: Path, name: str) -> None:
    path, minus, plus = _diff(name)
    source = (tree / path).read_text().splitlines()
    function = name.rsplit(".", 1)[1].split("__mutmut_")[0]
    function = function.split("ǁ")[-1] if "ǁ" in function else function.removeprefix("x_")
    start = next(i for i, line in enumerate(source) if re.match(rf"\s*def {re.escape(function)}\(", line))
    at = next(i for i in range(start, len(source) - len(minus) + 1)
              if all(source[i + j].strip() == minus[j].strip() for j in range(len(minus))))
    shift = len(source[at]) - len(source[at].lstrip()) - (len(minus[0]) - len(minus[0].lstrip()))
    source[at:at + len(minus)] = [" " * shift + line if line.strip() else line for line in plus]
    (tree / path).write_text("\n".join(source) + "\n")


def main(name: str, tests: list[str]) -> int:
    """0 when the tests fail on the mutant (killed), 1 when they pass (survived)."""
    with tempfile.TemporaryDirectory() as scratch:
        tree = Path(scratch)
        for part in COPIED:
            src = ROOT / part
            if src.is_dir():
                shutil.copytree(src, tree / part, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
            else:
                shutil.copy(src, tree / part)
        _apply(tree, name)
        run = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                             cwd=tree, env=dict(os.environ, PYTHONPATH=str(tree)), capture_output=True, text=True)
    if run.returncode not in (0, 1):
        print(run.stdout[-2000:], run.stderr[-2000:])
    print("KILLED" if run.returncode == 1 else "SURVIVED" if run.returncode == 0 else f"ERROR {run.returncode}", name)
    return 0 if run.returncode == 1 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2:]))
