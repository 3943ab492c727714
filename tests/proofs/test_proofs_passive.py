"""The omnidirectional passive bound's proofs: every sonar is covered, and the passive faults are caught."""

from __future__ import annotations

import pytest

from ark.verify import mutants, registry

BY_ID = {ob.id: ob for ob in registry.load_obligations()}


def test_omni_covers_every_sonar_both_ways() -> None:
    """SAFE-2: SAFE-2/omni proves one no-contact query per sonar and direction (decimal and binary64 constants)."""
    out = BY_ID["SAFE-2/omni"].run()
    assert out.proved, [f"{p.name}: {p.detail}" for p in out.failures()]
    goals = [p.name for p in out.parts if "gap > 0 until stopped" in p.name and "vacuity" not in p.name]
    assert len(goals) == 12 * 2 * 2
    for i in range(12):
        assert sum(name.startswith(f"sonar {i} (") for name in goals) == 4


def test_passive_dominance_and_float_parts() -> None:
    """ARB-3, SAFE-5, SAFE-7: the dominance has a query per sonar and direction (passive: all 12; still obstacles:
    those the path can turn towards); SAFE-5 covers passive_speed."""
    dom = BY_ID["ARB-3/passive"].run()
    assert dom.proved
    assert sum("passive bound" in p.name and "vacuity" not in p.name for p in dom.parts) == 24
    assert sum("still-obstacle bound" in p.name and "vacuity" not in p.name for p in dom.parts) == 16  # SAFE-7
    flt = BY_ID["SAFE-5/float"].run()
    assert flt.proved
    assert sum(p.name.startswith("float passive_speed") and "vacuity" not in p.name for p in flt.parts) == 24


@pytest.mark.parametrize("mid", ["passive-ignores-side-sonars", "passive-no-V-tau", "passive-fold-max"])
def test_passive_mutants_give_counterexamples(mid: str) -> None:
    """SAFE-2, ARB-3: each passive fault fails its obligation with a z3 counterexample, and the code is restored."""
    m = next(m for m in mutants.catalogue() if m.id == mid)
    with m.patch():
        out = BY_ID[m.killers[0]].run()
    assert not out.proved
    assert all(p.detail.startswith("counterexample") for p in out.failures())
    assert BY_ID[m.killers[0]].run().proved
