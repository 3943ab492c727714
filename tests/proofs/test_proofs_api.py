"""ark.verify.api.prove_all: the obligations for given parameters, keyed by obligation ID."""

from __future__ import annotations

from dataclasses import replace

from ark.params import load
from ark.verify import api, symbolic


def test_prove_all_for_the_bundled_robot_and_for_a_faster_one() -> None:
    """SAFE-3, TIME-1: the bundled robot passes; a faster top speed fails SAFE-3 by name; the robot is restored."""
    p = load()
    ok = api.prove_all(p, only=["SAFE-3/top-speed", "TIME-1/chain"])
    assert set(ok) == {"SAFE-3/top-speed", "TIME-1/chain"} and not api.failed(ok)
    fast = api.prove_all(p.replace(max_speed=0.5), only=["SAFE-3/top-speed"])
    assert api.failed(fast) == ["SAFE-3/top-speed"]
    assert symbolic.robot().max_speed == p.max_speed


def test_prove_all_names_the_timing_chain() -> None:
    """TIME-1: a control period equal to tau (built without load's check) fails TIME-1/chain."""
    p = load()
    tau = p.exact("timing.reaction_latency")
    bad = replace(p, control_period=float(tau), _exact=dict(p._exact, **{"timing.control_period": tau}))
    assert api.failed(api.prove_all(bad, only=["TIME-1"])) == ["TIME-1/chain"]
