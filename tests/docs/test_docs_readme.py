"""The README cannot go stale: every sample whose output it shows is run here and its output compared.

Sample format (README.md, "Conventions of this README"):

* a fenced ``console`` block: lines starting ``$ `` are shell commands (``ark`` is this tree's command),
  run from a scratch folder that sees the repository's ``maps/``, ``scenarios/``, ``spec/`` and ``proofs/``;
  the lines up to the next ``$ `` are that command's expected standard output;
* a fenced ``python`` block directly followed by a fenced ``output`` block: the code runs from the repository
  root and must print the output block;
* in an expected line, numbers may differ from the real ones by the block's tolerance, set by an HTML comment
  ``<!-- sample: tolerance 5% -->`` just above the block (default 0: exact up to the digits shown); ``…``
  stands for any text within a line, and a line holding only ``...`` for any number of lines.

A behaviour change that alters a shown number beyond its tolerance fails here, naming the sample, so the
README is updated with the change instead of drifting from it.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")
FENCE = re.compile(r"^```(\w*)\s*$")
TOLERANCE = re.compile(r"<!--\s*sample:\s*tolerance\s+(\d+(?:\.\d+)?)%\s*-->")
SHARED = ("maps", "scenarios", "spec", "proofs")  # what a console sample may read, relative to its folder


@dataclass(frozen=True)
class Sample:
    """One checked sample: where it is, how to run it, what it must print."""

    line: int
    kind: str  # "console" or "python"
    code: str
    expected: list[str]
    tolerance: float

    @property
    def name(self) -> str:
        first = self.code.strip().splitlines()[0]
        return f"README.md:{self.line} {first[:60]}"


def _blocks(text: str) -> list[tuple[int, str, list[str], float]]:
    """(line, language, lines, tolerance) of every fenced block."""
    out: list[tuple[int, str, list[str], float]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m is None:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        before = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
        tol = TOLERANCE.search(before)
        out.append((i + 1, m.group(1), lines[i + 1:j], float(tol.group(1)) / 100 if tol else 0.0))
        i = j + 1
    return out


def samples(text: str) -> list[Sample]:
    """Every checked sample of a README text: console blocks, and python blocks followed by an output block."""
    found: list[Sample] = []
    blocks = _blocks(text)
    for k, (line, lang, body, tol) in enumerate(blocks):
        if lang == "console":
            current: list[str] = []
            command: tuple[int, str] | None = None
            for n, row in enumerate(body, start=line + 1):
                if row.startswith("$ "):
                    if command is not None:
                        found.append(Sample(command[0], "console", command[1], current, tol))
                    command, current = (n, row[2:]), []
                elif command is not None:
                    current.append(row)
            if command is not None:
                found.append(Sample(command[0], "console", command[1], current, tol))
        elif lang == "python" and k + 1 < len(blocks) and blocks[k + 1][1] == "output":
            found.append(Sample(line, "python", "\n".join(body) + "\n", blocks[k + 1][2], blocks[k + 1][3] or tol))
    return found


def _digits(token: str) -> int:
    return len(token.split(".")[1]) if "." in token else 0


def _line_matches(expected: str, actual: str, tol: float) -> bool:
    """Text equal (``…`` matching anything), numbers within ``tol`` (relative) or the precision shown."""
    pattern = ""
    for part in re.split(r"(…|-?\d+(?:\.\d+)?)", expected):
        is_number = NUMBER.fullmatch(part or "x") is not None
        pattern += "(.*?)" if part == "…" else r"(-?\d+(?:\.\d+)?)" if is_number else re.escape(part)
    m = re.fullmatch(pattern, actual.rstrip())
    if m is None:
        return False
    wanted = [p for p in re.split(r"(…|-?\d+(?:\.\d+)?)", expected) if p == "…" or NUMBER.fullmatch(p or "x")]
    for want, got in zip(wanted, m.groups(), strict=True):
        if want == "…":
            continue
        e, a = float(want), float(got)
        if not math.isclose(a, e, rel_tol=tol, abs_tol=0.5 * 10 ** -_digits(want) + 1e-12):
            return False
    return True


def matches(expected: list[str], actual: list[str], tol: float) -> bool:
    """Whether ``actual`` lines fit ``expected`` (``...`` lines match any run of lines)."""
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head.strip() == "...":
        return any(matches(rest, actual[i:], tol) for i in range(len(actual) + 1))
    return bool(actual) and _line_matches(head, actual[0], tol) and matches(rest, actual[1:], tol)


def _run(sample: Sample, scratch: Path) -> str:
    path = os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": path}
    if sample.kind == "python":
        done = subprocess.run([sys.executable, "-c", sample.code], cwd=REPO, capture_output=True, text=True,
                              timeout=600, env=env)
    else:
        for name in SHARED:
            if not (scratch / name).exists():
                (scratch / name).symlink_to(REPO / name)
        words = shlex.split(sample.code)
        if words[0] == "ark":
            words = [sys.executable, "-m", "ark", *words[1:]]
        done = subprocess.run(words, cwd=scratch, capture_output=True, text=True, timeout=600, env=env)
    assert "Traceback" not in done.stderr, done.stderr
    return done.stdout


ALL = samples(README.read_text(encoding="utf-8"))


def test_the_readme_has_samples_under_test() -> None:
    kinds = {s.kind for s in ALL}
    assert kinds == {"console", "python"} and len(ALL) >= 8, [s.name for s in ALL]
    assert all(s.expected for s in ALL), "a sample without expected output"


@pytest.mark.parametrize("sample", ALL, ids=[s.name for s in ALL])
def test_readme_sample_prints_what_the_readme_shows(sample: Sample, tmp_path: Path) -> None:
    """DOC-1: the sample runs as written and prints its expected output (numbers within the stated tolerance)."""
    actual = _run(sample, tmp_path).splitlines()
    assert matches(sample.expected, actual, sample.tolerance), (
        f"{sample.name} is stale (tolerance {sample.tolerance:.0%}): README shows\n"
        + "\n".join(sample.expected) + "\n\nbut it prints\n" + "\n".join(actual))


def test_the_matcher_catches_a_changed_number_and_allows_the_tolerance() -> None:
    assert matches(["GOAL after 37.37 s"], ["GOAL after 37.37 s"], 0.0)
    assert not matches(["GOAL after 37.37 s"], ["GOAL after 37.39 s"], 0.0)
    assert matches(["GOAL after 37.37 s"], ["GOAL after 39.00 s"], 0.05)
    assert not matches(["1 replans"], ["4 replans"], 0.10)
    assert not matches(["GOAL after 37 s"], ["BLOCKED after 37 s"], 0.5)
    assert matches(["a", "...", "z"], ["a", "b", "c", "z"], 0.0) and not matches(["a", "z"], ["a", "b", "z"], 0.0)
    assert matches(["wall time … s"], ["wall time 12.5 s"], 0.0)


def _linked(text: str) -> list[str]:
    return re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)


def test_every_linked_file_exists_and_every_image_is_committed() -> None:
    """Links in README.md and docs/*.md point at files of the repository; the images among them are tracked."""
    tracked = set(subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                                 check=True).stdout.splitlines())
    for doc in [README, *sorted((REPO / "docs").glob("*.md"))]:
        for target in _linked(doc.read_text(encoding="utf-8")):
            if re.match(r"\w+://", target):
                continue
            path = (doc.parent / target).resolve()
            assert path.exists(), f"{doc.name} links {target}, which does not exist"
            if path.suffix in (".png", ".svg", ".gif", ".jpg"):
                assert str(path.relative_to(REPO)) in tracked, f"{doc.name} links {target}, which is not committed"


def test_the_readme_stays_short_with_a_table_of_contents() -> None:
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 460
    assert "## Contents" in text
    headings = re.findall(r"^## (.+)$", text, re.M)
    contents = text.split("## Contents", 1)[1].split("\n## ", 1)[0]
    for heading in headings:
        if heading != "Contents":
            assert f"[{heading}]" in contents, f"the table of contents misses {heading!r}"
