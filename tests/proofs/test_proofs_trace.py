"""The traceability check: every spec ID needs a proof or a test that names it."""

from __future__ import annotations

from pathlib import Path

from ark.verify import registry, trace


def test_missing_id_is_caught(tmp_path: Path) -> None:
    """An ID with neither a proof nor a test is reported missing; docstrings, names and proofs all count."""
    spec = tmp_path / "SPEC.md"
    spec.write_text("# spec\n\n- ZED-1: one.\n- ZED-2: two.\n- ZED-3: three.\n- ZED-LIVE: four.\n", encoding="utf-8")
    tests = tmp_path / "tests"
    tests.mkdir()
    (tests / "test_zed.py").write_text(
        'def test_one():\n    """ZED-1: checked."""\n\n\ndef test_zed_live_runs():\n    pass\n\n\n'
        'def helper():\n    """ZED-2 is not a test."""\n', encoding="utf-8")
    result = trace.check({"ZED-3": ["Z/3"]}, spec_path=spec, tests_dir=tests)
    assert result.ids == ("ZED-1", "ZED-2", "ZED-3", "ZED-LIVE")
    assert result.missing == ("ZED-2",)
    assert not result.ok
    assert "ZED-1" in result.by_test and "ZED-LIVE" in result.by_test and result.by_proof["ZED-3"] == ["Z/3"]


def test_prefix_does_not_count(tmp_path: Path) -> None:
    """SAFE-10 in a docstring does not cover SAFE-1."""
    spec = tmp_path / "SPEC.md"
    spec.write_text("- SAFE-1: a.\n", encoding="utf-8")
    tests = tmp_path / "tests"
    tests.mkdir()
    (tests / "test_x.py").write_text('def test_x():\n    """SAFE-10 only."""\n', encoding="utf-8")
    assert trace.check({}, spec_path=spec, tests_dir=tests).missing == ("SAFE-1",)


def test_undefined_proof_id_is_caught(tmp_path: Path) -> None:
    """An obligation that claims an ID the spec does not define fails the check."""
    spec = tmp_path / "SPEC.md"
    spec.write_text("- A-1: a.\n", encoding="utf-8")
    (tmp_path / "tests").mkdir()
    result = trace.check({"A-1": ["o"], "A-9": ["p"]}, spec_path=spec, tests_dir=tmp_path / "tests")
    assert result.unknown_proof_ids == ("A-9",) and not result.ok


def test_proof_spec_ids_in_the_real_spec() -> None:
    """Every spec ID the obligations discharge is defined in spec/SPEC.md."""
    ids = set(trace.spec_ids(trace.SPEC_PATH.read_text(encoding="utf-8")))
    claimed = {s for ob in registry.load_obligations() for s in ob.spec_ids }
    assert claimed <= ids, claimed - ids
