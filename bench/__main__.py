"""Run every benchmark module ``bench/bench_*.py`` in turn (``make bench``); each defines ``main()``."""

from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path


def main() -> int:
    """Import and run each benchmark; a failing one is reported and the rest still run. Exit 1 if any failed."""
    names = sorted(p.stem for p in Path(__file__).resolve().parent.glob("bench_*.py"))
    failed = []
    for name in names:
        print(f"==== {name} ====", flush=True)
        start = time.perf_counter()
        try:
            importlib.import_module(f"bench.{name}").main()
        except Exception as exc:  # report and go on: one broken benchmark should not hide the others
            print(f"{name}: FAILED: {type(exc).__name__}: {exc}", flush=True)
            failed.append(name)
        print(f"==== {name}: {time.perf_counter() - start:.1f} s ====\n", flush=True)
    if failed:
        print("failed: " + ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
