"""Traceability: every requirement ID in ``spec/SPEC.md`` is discharged by a proof or a test naming it.

Requirement lines look like ``- SAFE-1: ...`` (an ID is upper-case words and numbers joined by hyphens,
e.g. ``PLAN-3``, ``CTL-LIVE``). A proof covers the IDs in its obligation's ``spec_ids``; a test covers an
ID its name (``test_safe_1_...``) or its docstring mentions (test functions and test classes, found with
``ast`` in ``tests/**/test_*.py``).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

__all__ = ["SPEC_PATH", "TESTS_DIR", "Trace", "check", "spec_ids", "test_mentions"]

_ROOT = Path(__file__).resolve().parents[2]
SPEC_PATH = _ROOT / "spec" / "SPEC.md"
TESTS_DIR = _ROOT / "tests"

_ID = r"[A-Z][A-Z0-9]*(?:-[A-Z0-9]+)+"
_SPEC_LINE = re.compile(rf"^\s*[-*]\s+\**`?({_ID})`?\**\s*:", re.MULTILINE)


def spec_ids(text: str) -> list[str]:
    """The requirement IDs defined in a spec text, in order."""
    return list(dict.fromkeys(_SPEC_LINE.findall(text)))


def _mentions(text: str, ids: Iterable[str], *, in_name: bool = False) -> set[str]:
    # in a name (test_safe_1_x -> TEST-SAFE-1-X) an ID follows a hyphen; in prose it stands alone
    before = r"(?<![A-Za-z0-9])" if in_name else r"(?<![A-Za-z0-9-])"
    return {i for i in ids if re.search(rf"{before}{re.escape(i)}(?![A-Za-z0-9])", text)}


def test_mentions(tests_dir: Path, ids: Iterable[str]) -> dict[str, list[str]]:
    """ID -> tests (``file::name``) whose name or docstring names it."""
    wanted = list(ids)
    found: dict[str, list[str]] = {}
    for path in sorted(tests_dir.rglob("test_*.py")):
        try:
            tree = ast.parse(path.read_text(encoding="utf-8"))
        except (SyntaxError, UnicodeDecodeError):
            continue
        for node in ast.walk(tree):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                continue
            if not node.name.lower().startswith("test") and not isinstance(node, ast.ClassDef):
                continue
            name_text = node.name.upper().replace("_", "-")
            doc = ast.get_docstring(node) or ""
            hits = _mentions(name_text, wanted, in_name=True) | _mentions(doc, wanted)
            for i in hits:
                found.setdefault(i, []).append(f"{path.relative_to(tests_dir.parent)}::{node.name}")
    return found


@dataclass(frozen=True)
class Trace:
    """The traceability result: every spec ID and what discharges it; ``missing`` must be empty."""

    ids: tuple[str, ...]
    by_proof: dict[str, list[str]]
    by_test: dict[str, list[str]]
    missing: tuple[str, ...]
    unknown_proof_ids: tuple[str, ...]  # spec IDs an obligation claims that the spec does not define

    @property
    def ok(self) -> bool:
        """True when every ID is covered and no obligation names an undefined ID."""
        return not self.missing and not self.unknown_proof_ids


def check(proof_ids: dict[str, list[str]], *, spec_path: Path = SPEC_PATH, tests_dir: Path = TESTS_DIR) -> Trace:
    """Check ``spec_path`` against the obligations (spec ID -> obligation IDs) and the tests in ``tests_dir``."""
    ids = spec_ids(spec_path.read_text(encoding="utf-8"))
    by_test = test_mentions(tests_dir, ids)
    by_proof = {i: proof_ids[i] for i in ids if i in proof_ids}
    missing = tuple(i for i in ids if i not in by_proof and i not in by_test)
    unknown = tuple(sorted(set(proof_ids) - set(ids)))
    return Trace(tuple(ids), by_proof, by_test, missing, unknown)
