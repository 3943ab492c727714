"""ark: certified navigation for mobile robots.

A lattice planner whose every plan carries a checkable certificate, and a reactive controller
(escape > avoid > move, with a safety governor) whose safety is proved with z3 about the very
transition code that runs. Names are imported lazily so ``import ark`` stays cheap.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ark.errors import ArkError, InvalidArgument, MapError, ParamError
    from ark.params import RobotParams
    from ark.types import Command, Decision, Percept, Pose, Status
    from ark.world.model import World

__version__ = "0.1.0"

# public name -> module that defines it
_LAZY: dict[str, str] = {
    "ArkError": "ark.errors",
    "InvalidArgument": "ark.errors",
    "MapError": "ark.errors",
    "ParamError": "ark.errors",
    "RobotParams": "ark.params",
    "Command": "ark.types",
    "Decision": "ark.types",
    "Percept": "ark.types",
    "Pose": "ark.types",
    "Status": "ark.types",
    "World": "ark.world.model",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'ark' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
