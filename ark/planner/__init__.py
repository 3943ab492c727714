"""The GOFAIR planner: an (x, y, theta) lattice search whose every answer carries a checkable certificate.

``plan`` (``ark.planner.api``) runs the whole pipeline; ``Grid`` (``ark.planner.grid``) is the reusable
rasterised map (``grid.with_obstacle(...)`` for cheap replans); ``check`` (``ark.planner.certificate``)
verifies a certificate independently of the search. Names load lazily, so importing the checker does not
import the search.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ark.planner.api import PlanResult as PlanResult
    from ark.planner.api import plan as plan
    from ark.planner.certificate import Certificate as Certificate
    from ark.planner.certificate import Verdict as Verdict
    from ark.planner.certificate import check as check
    from ark.planner.grid import Grid as Grid
    from ark.planner.lattice import LatticeSpec as LatticeSpec
    from ark.planner.metrics import METRICS as METRICS
    from ark.planner.peephole import Segment as Segment

_LAZY: dict[str, str] = {
    "plan": "ark.planner.api",
    "PlanResult": "ark.planner.api",
    "Certificate": "ark.planner.certificate",
    "Verdict": "ark.planner.certificate",
    "check": "ark.planner.certificate",
    "Grid": "ark.planner.grid",
    "LatticeSpec": "ark.planner.lattice",
    "METRICS": "ark.planner.metrics",
    "Segment": "ark.planner.peephole",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ark.planner' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
