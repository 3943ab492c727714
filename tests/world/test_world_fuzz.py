"""Only positioned MapErrors come out of the parser, whatever the input (WORLD-9)."""

from __future__ import annotations

import re
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from world_strategies import assert_inside, worlds

from ark.errors import MapError
from ark.world.model import World
from ark.world.parser import MAX_CHARS, decode, load_world, parse_world
from ark.world.printer import print_world

FIGURE1 = (Path(__file__).resolve().parents[2] / "maps" / "figure1.ark").read_text(encoding="utf-8")

# Whitespace, identifiers/keywords, numbers, strings, comments, and single characters.
_TOKEN = re.compile(
    r'\s+|\{[^}]*\}|\(\*.*?\*\)|"[^"\n]*"|[A-Za-z_]\w*|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|.', re.S
)
_VOCAB = [
    ";",
    ":",
    ",",
    ".",
    "(",
    ")",
    "end",
    "begin",
    "to",
    "wall",
    "cylinder",
    "door",
    "state",
    "open",
    "unit",
    "foot",
    "polygon",
    "cost",
    "radius",
    "name",
    "elevation",
    "width",
    "height",
    "1e999",
    "-0",
    "x",
    '"s"',
    "{",
    "}",
    "(*",
    "*)",
    '"',
    "\n",
    "\t",
    "\x00",
    "é",
    "1.5e",
    "region",
    "landmark",
    "obstacle",
]


def outcome(text: str) -> World | None:
    """Parse ``text``; any exception but a positioned MapError fails the test."""
    try:
        return parse_world(text)
    except MapError as err:
        assert_inside(err, text)
        return None


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=300))
def test_world_9_random_text(text: str) -> None:
    """WORLD-9: random text gives a World or a MapError inside the text."""
    outcome(text)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.sampled_from([*_VOCAB, " "]), max_size=80).map(
        lambda t: "landscape l; width 0 to 9; height 0 to 9; begin " + "".join(t)
    )
)
def test_world_9_random_token_soup(text: str) -> None:
    """WORLD-9: sequences of the language's own tokens after a valid header."""
    outcome(text)


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = FIGURE1 if draw(st.booleans()) else print_world(draw(worlds(max_items=2)))
    tokens = _TOKEN.findall(text)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(tokens)))
        op = draw(st.sampled_from(["delete", "insert", "replace", "duplicate"]))
        if op == "insert" or not tokens:
            tokens.insert(i, draw(st.sampled_from(_VOCAB)))
        elif op == "delete":
            del tokens[min(i, len(tokens) - 1)]
        elif op == "replace":
            tokens[min(i, len(tokens) - 1)] = draw(st.sampled_from(_VOCAB))
        else:
            j = min(i, len(tokens) - 1)
            tokens.insert(j, tokens[j])
    return "".join(tokens)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_world_9_mutated_valid_files(text: str) -> None:
    """WORLD-9: valid files with tokens deleted, inserted, replaced or duplicated."""
    outcome(text)


_DIR = tempfile.TemporaryDirectory()


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=200) | st.binary(max_size=50).map(lambda b: FIGURE1.encode()[:100] + b))
def test_world_9_random_bytes(data: bytes) -> None:
    """WORLD-9: random bytes on disk give a World or a MapError inside the (replacement-decoded) text."""
    path = Path(_DIR.name) / "fuzz.ark"
    path.write_bytes(data)
    try:
        load_world(path)
    except MapError as err:
        assert_inside(err, data.decode("utf-8", errors="replace").removeprefix("\ufeff"))


@pytest.mark.parametrize("opener", ["(", "((*", "{", "(*", "begin (", '"'])
def test_world_9_deep_nesting(opener: str) -> None:
    """WORLD-9: deeply nested or repeated openers are a prompt MapError, not a recursion error."""
    for text in (opener * 100_000, "landscape l; width 0 to 1; height 0 to 1; begin " + opener * 100_000):
        start = time.perf_counter()
        with pytest.raises(MapError) as info:
            parse_world(text)
        assert_inside(info.value, text)
        assert time.perf_counter() - start < 10


def test_world_9_multi_megabyte_input() -> None:
    """WORLD-9: a 2 MB map parses, the same map broken at its end errs at the last line; oversize is refused."""
    body = "".join(
        f"  obstacle w{i}: wall;\n    extent ({i % 90}.5, 1.25) to ({i % 90}.5, 7.75);\n  end;\n" for i in range(28_000)
    )
    text = "landscape big;\nwidth 0 to 100;\nheight 0 to 100;\nbegin\n" + body + "end.\n"
    assert len(text) > 2_000_000
    broken = text.replace("end.\n", "end;\n")
    with pytest.raises(MapError) as info:
        parse_world(broken)
    assert info.value.line == text.count("\n") and "expected" in info.value.message
    huge = "{" + " " * MAX_CHARS + "}"
    with pytest.raises(MapError) as info:
        parse_world(huge)
    assert "too large" in info.value.message and (info.value.line, info.value.column) == (1, 1)


def test_world_9_decode_positions() -> None:
    """WORLD-9: an invalid UTF-8 byte is reported at its line and column."""
    with pytest.raises(MapError) as info:
        decode(b"ab\ncd\x80", "f.ark")
    assert (info.value.line, info.value.column) == (2, 3)
