"""Summarise a mutmut run (``mutants/**/*.meta``): verdicts overall and by file, and the kill rates.

Run from the tree's root after ``mutmut run`` (``make mutate`` does): ``python tests/mutation/summary.py``.
Timeouts are shown apart; the rates are given with mutmut's "no tests" mutants (no killer reaches the
function) counted as survivors, and without them.
"""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path

from mutmut.stats import status_by_exit_code


def main(root: Path = Path("mutants")) -> int:
    """Print the table; exit 1 when there is no finished run to read."""
    by_file: dict[str, collections.Counter[str]] = {}
    for meta in sorted(root.glob("**/*.py.meta")):
        counts: collections.Counter[str] = collections.Counter()
        for code in json.loads(meta.read_text())["exit_code_by_key"].values():
            counts[status_by_exit_code[code]] += 1
        by_file[str(meta.relative_to(root)).removesuffix(".meta")] = counts
    total = sum(by_file.values(), collections.Counter())
    if not total:
        print("no mutmut results under", root)
        return 1
    names = ["killed", "timeout", "survived", "no tests", "suspicious", "segfault", "not checked", "skipped"]
    names += sorted(set(total) - set(names))
    print(f"{'file':32}" + "".join(f"{n:>12}" for n in names))
    for path, counts in [*by_file.items(), ("total", total)]:
        if sum(counts.values()):
            print(f"{path:32}" + "".join(f"{counts[n]:>12}" for n in names))
    n = sum(total.values())
    dead = total["killed"] + total["timeout"]
    reached = n - total["no tests"]
    print(f"\n{n} mutants; killed {total['killed']}, timeout {total['timeout']}, survived {total['survived']}, "
          f"no tests {total['no tests']}, not checked {total['not checked']}")
    print(f"killed (timeouts counted as killed) / all mutants:              {dead}/{n} = {100 * dead / n:.1f} %")
    print(f"killed (timeouts counted as killed) / mutants a killer reaches: {dead}/{reached} = "
          f"{100 * dead / max(reached, 1):.1f} %")
    print(f"killed without timeouts / all mutants:                          {total['killed']}/{n} = "
          f"{100 * total['killed'] / n:.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
