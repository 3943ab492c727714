"""Finding the obligations: every module ``proofs/<area>.py`` defines ``obligations() -> list[Obligation]``.

The ``proofs/`` directory sits next to the ``ark`` package in the source tree; modules are loaded from
their files (``proofs`` is not an installed package), in file-name order, and IDs must be unique.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

from ark.verify.obligation import Obligation

__all__ = ["PROOFS_DIR", "load_module", "load_obligations"]

PROOFS_DIR = Path(__file__).resolve().parents[2] / "proofs"


def load_module(path: Path) -> ModuleType:
    """Import one proof module from its file (cached in ``sys.modules`` as ``proofs.<stem>``)."""
    name = f"proofs.{path.stem}"
    cached = sys.modules.get(name)
    if cached is not None and Path(getattr(cached, "__file__", "") or "").resolve() == path.resolve():
        return cached
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load proof module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def load_obligations(directory: Path | None = None) -> list[Obligation]:
    """Every obligation of every proof module, in module then definition order; IDs are checked unique."""
    root = directory or PROOFS_DIR
    found: list[Obligation] = []
    for path in sorted(root.glob("*.py")):
        if path.name.startswith("_"):
            continue
        module = load_module(path)
        make = getattr(module, "obligations", None)
        if make is None:
            continue
        found.extend(make())
    seen: set[str] = set()
    for ob in found:
        if ob.id in seen:
            raise ValueError(f"duplicate obligation ID {ob.id}")
        seen.add(ob.id)
    return found
