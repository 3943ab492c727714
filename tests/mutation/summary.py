"""Summarise a mutmut run (``mutants/**/*.meta``): verdicts overall and by file, and the kill rates.

Run from the tree's root after ``mutmut run`` (``make mutate`` does): ``python tests/mutation/summary.py``.
Timeouts are shown apart; the rates are given with mutmut's "no tests" mutants (no killer reaches the
function) counted as survivors, and without them. Survivors listed in ``equivalent.txt`` (each with the
reason it is equivalent) are counted apart; the rest are printed by name.
"""

from __future__ import annotations

import collections
import json
import sys
from pathlib import Path

from mutmut.stats import status_by_exit_code

EQUIVALENT = Path(__file__).with_name("equivalent.txt")
KILLED_AFTER = Path(__file__).with_name("killed_after.txt")


def _listed(path: Path) -> dict[str, str]:
    """``name rest-of-line`` pairs of a list file (``#`` lines are comments)."""
    out = {}
    for line in path.read_text().splitlines() if path.exists() else []:
        if line.strip() and not line.startswith("#"):
            name, _, rest = line.partition(" ")
            out[name] = rest
    return out


def main(root: Path = Path("mutants")) -> int:
    """Print the table; exit 1 when there is no run to read."""
    by_file: dict[str, collections.Counter[str]] = {}
    equivalent = _listed(EQUIVALENT)
    killed_after = _listed(KILLED_AFTER)
    unexplained: list[str] = []
    for meta in sorted(root.glob("**/*.py.meta")):
        counts: collections.Counter[str] = collections.Counter()
        for name, code in json.loads(meta.read_text())["exit_code_by_key"].items():
            status = status_by_exit_code[code]
            if status in ("survived", "no tests") and name in killed_after:
                status = "killed after"
            elif status == "survived" and name in equivalent:
                status = "equivalent"
            elif status in ("survived", "no tests"):
                unexplained.append(f"{name}: {status}")
            counts[status] += 1
        by_file[str(meta.relative_to(root)).removesuffix(".meta")] = counts
    total = sum(by_file.values(), collections.Counter())
    if not total:
        print("no mutmut results under", root)
        return 1
    names = ["killed", "killed after", "timeout", "equivalent", "survived", "no tests", "suspicious", "segfault",
             "not checked", "skipped"]
    names += sorted(set(total) - set(names))
    print(f"{'file':32}" + "".join(f"{n:>12}" for n in names))
    for path, counts in [*by_file.items(), ("total", total)]:
        if sum(counts.values()):
            print(f"{path:32}" + "".join(f"{counts[n]:>12}" for n in names))
    n = sum(total.values()) - total["not checked"]
    dead = total["killed"] + total["timeout"]
    reached = n - total["no tests"]
    print(f"\n{n} mutants judged ({total['not checked']} not checked); killed {total['killed']}, timeout "
          f"{total['timeout']}, survived {total['survived'] + total['equivalent'] + total['killed after']} "
          f"({total['equivalent']} of them equivalent, {total['killed after']} killed by tests added after the run), "
          f"no tests {total['no tests']}")
    print("\nas the run judged them:")
    print(f"killed (timeouts counted as killed) / all judged:               {dead}/{n} = {100 * dead / n:.1f} %")
    print(f"killed (timeouts counted as killed) / mutants a killer reaches: {dead}/{reached} = "
          f"{100 * dead / max(reached, 1):.1f} %")
    print(f"killed without timeouts / all judged:                           {total['killed']}/{n} = "
          f"{100 * total['killed'] / n:.1f} %")
    after = dead + total["killed after"]
    live = n - total["equivalent"]
    print("with the tests added after the run (killed_after.txt, each shown with tests/mutation/apply_one.py):")
    print(f"killed (with timeouts) / all judged:                            {after}/{n} = {100 * after / n:.1f} %")
    print(f"killed (with timeouts) / judged and not equivalent:             {after}/{live} = "
          f"{100 * after / max(live, 1):.1f} %")
    print(f"\nunexplained survivors and no-tests mutants ({len(unexplained)}):")
    for line in unexplained:
        print("   ", line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
