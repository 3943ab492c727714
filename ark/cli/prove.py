"""``ark prove``: discharge every proof obligation and print the table; writes nothing unless asked.

Options: ``--json`` (machine-readable), ``--only ID`` (an obligation ID or a spec ID it covers; repeatable),
``--mutants`` (run the seeded-fault catalogue and print the mutation score), ``--write-report`` (write
``proofs/REPORT.md`` and the untracked ``proofs/timings.json``), ``--check-report`` (fail if
``proofs/REPORT.md`` differs from this run in a result, a statement, a constant of ``spec/robot.toml`` or a
proved source file's hash; timings are never compared), ``--no-trace`` (skip the traceability check), ``--jobs
N`` (worker processes for the obligations; default two where there are two cores). Exit 0 when everything is
proved (and, for ``--mutants``, every mutant is killed), 1 otherwise, 2 for an unknown ``--only`` ID.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from ark.cli import wrote

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--only", action="append", default=[], metavar="ID",
                        help="run only this obligation (or the obligations covering this spec ID); repeatable")
    parser.add_argument("--mutants", action="store_true", help="run the mutant catalogue; print the mutation score")
    parser.add_argument("--write-report", action="store_true",
                        help="write proofs/REPORT.md (and the untracked proofs/timings.json)")
    parser.add_argument("--check-report", action="store_true",
                        help="exit 1 when proofs/REPORT.md differs from this run (results, constants, file hashes)")
    parser.add_argument("--no-trace", action="store_true", help="skip the spec traceability check")
    parser.add_argument("--jobs", type=int, default=0, metavar="N",
                        help="worker processes for the obligations (default: 2 where there are two cores)")


def _select(obligations: list[Any], only: list[str]) -> list[Any] | None:
    if not only:
        return obligations
    chosen = [ob for ob in obligations if ob.id in only or any(s in only for s in ob.spec_ids)]
    known = {ob.id for ob in obligations} | {s for ob in obligations for s in ob.spec_ids}
    unknown = [i for i in only if i not in known]
    if unknown:
        print(f"ark prove: error: no obligation or spec ID {', '.join(unknown)}", file=sys.stderr)
        return None
    return chosen


def _table(rows: list[tuple[str, str, str, str]]) -> str:
    head = ("ID", "statement", "result", "seconds")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(3)]
    widths[1] = min(widths[1], 88)
    out = []
    for r in [head, *rows]:
        st = r[1] if len(r[1]) <= widths[1] else r[1][: widths[1] - 3] + "..."
        out.append(f"{r[0].ljust(widths[0])}  {st.ljust(widths[1])}  {r[2].ljust(widths[2])}  {r[3].rjust(7)}")
    return "\n".join(out)


def _run_mutants(as_json: bool) -> int:
    from ark.verify import mutants

    start = time.perf_counter()
    results = mutants.run_catalogue()
    total = time.perf_counter() - start
    killed = sum(1 for r in results if r.killed)
    score = 100.0 * killed / len(results) if results else 0.0
    if as_json:
        print(json.dumps({
            "mutants": [{"id": r.mutant.id, "description": r.mutant.description, "killed": r.killed,
                         "killed_by": r.killed_by, "error": r.error, "seconds": round(r.seconds, 3)}
                        for r in results],
            "killed": killed, "total": len(results), "score": score, "seconds": round(total, 3)}, indent=2))
    else:
        for r in results:
            verdict = f"killed by {', '.join(r.killed_by)}" if r.killed else (
                f"NOT APPLIED ({r.error})" if r.error else "SURVIVED")
            print(f"{r.mutant.id:<28} {verdict:<40} {r.seconds:6.2f} s  {r.mutant.description}")
        print(f"mutation score: {killed}/{len(results)} = {score:.0f} % in {total:.1f} s")
    return 0 if results and killed == len(results) else 1


def run(args: argparse.Namespace) -> int:
    """Run the obligations (or the mutants); returns the exit code."""
    from ark.verify import api, registry, report, symbolic, trace

    if not registry.PROOFS_DIR.is_dir():
        print(f"ark prove: error: the proof modules are not here ({registry.PROOFS_DIR}): run from a source checkout",
              file=sys.stderr)
        return 2
    if args.mutants:
        return _run_mutants(args.json)
    obligations = registry.load_obligations()
    chosen = _select(obligations, args.only)
    if chosen is None:
        return 2
    from ark.verify import gate

    code = gate.code_hash()
    start = time.perf_counter()
    jobs = args.jobs if args.jobs > 0 else api.default_jobs()
    # a caller (``ark demo``) may pass ``progress(done, total, obligation, outcome)`` to hear of each result
    progress = getattr(args, "progress", None)
    heard: list[int] = []

    def on_result(index: int, outcome: Any) -> None:
        heard.append(index)
        if progress is not None:
            progress(len(heard), len(chosen), chosen[index], outcome)

    results = list(zip(chosen, api.run_obligations(chosen, jobs=jobs, on_result=on_result), strict=True))
    total = time.perf_counter() - start
    ok = all(out.proved for _, out in results)
    if not args.only:  # the run-time gate then finds the bundled robot proved (ark.verify.gate)
        gate.record_bundled(results, code, total)

    trace_result = None
    if not args.only and not args.no_trace:
        covering: dict[str, list[str]] = {}
        for ob in obligations:
            for s in ob.spec_ids:
                covering.setdefault(s, []).append(ob.id)
        trace_result = trace.check(covering)
        ok = ok and trace_result.ok

    stale: tuple[set[Any], set[Any]] | None = None
    moved: list[str] = []
    written: list[object] = []
    if not args.only and (args.check_report or args.write_report):
        pinned = report.pins(symbolic.robot())
        if args.check_report:
            old = report.REPORT_PATH.read_text(encoding="utf-8") if report.REPORT_PATH.exists() else ""
            stale = report.stale_rows(old, report.rows_of(results))
            moved = report.stale_pins(old, pinned)
            ok = ok and not (stale[0] or stale[1] or moved)
        if args.write_report:
            report.REPORT_PATH.write_text(report.render(results, pinned) + "\n", encoding="utf-8")
            report.TIMINGS_PATH.write_text(report.timings_json(results, total_seconds=total) + "\n",
                                           encoding="utf-8")
            written.append(report.REPORT_PATH)

    if args.json:
        payload: dict[str, Any] = {
            "ok": ok,
            "seconds": round(total, 3),
            "obligations": [{
                "id": ob.id, "covers": list(ob.spec_ids), "statement": ob.statement, "assumptions": ob.assumptions,
                "result": out.result, "seconds": round(out.seconds, 3),
                "parts": [{"name": p.name, "ok": p.ok, "detail": p.detail, "seconds": round(p.seconds, 3)}
                          for p in out.parts]} for ob, out in results],
        }
        if trace_result is not None:
            payload["trace"] = {"ok": trace_result.ok, "missing": list(trace_result.missing),
                                "unknown_proof_ids": list(trace_result.unknown_proof_ids)}
        if stale is not None:
            payload["report_stale"] = bool(stale[0] or stale[1] or moved)
            payload["pins_changed"] = moved
        print(json.dumps(payload, indent=2))
        wrote(*written, json_mode=True)
        return 0 if ok else 1

    print(_table([(ob.id, ob.statement, out.result, f"{out.seconds:.3f}") for ob, out in results]))
    for ob, out in results:
        for part in out.parts if ob.kind == "check" else out.failures():
            mark = "ok" if part.ok else "FAILED"
            detail = part.detail.replace(" | ", "\n    ") if not part.ok else part.detail  # counterexample steps
            print(f"{ob.id}: {mark} {part.name}: {detail}")
    proved = sum(1 for _, out in results if out.proved)
    print(f"{proved}/{len(results)} obligations proved in {total:.2f} s")
    if trace_result is not None:
        if trace_result.missing:
            print(f"traceability: FAILED: no proof or test names {', '.join(trace_result.missing)}")
        if trace_result.unknown_proof_ids:
            undefined = ", ".join(trace_result.unknown_proof_ids)
            print(f"traceability: FAILED: obligations name undefined spec IDs {undefined}")
        if trace_result.ok:
            print(f"traceability: all {len(trace_result.ids)} spec IDs covered")
    if stale is not None:
        if stale[0] or stale[1] or moved:
            print("proofs/REPORT.md is stale: run `ark prove --write-report` to regenerate it", file=sys.stderr)
            for key in moved:
                print(f"  changed since the report: {key}", file=sys.stderr)
            for row in sorted(stale[0]):
                print(f"  only in report: {row.id}: {row.result}: {row.statement}", file=sys.stderr)
            for row in sorted(stale[1]):
                print(f"  only in this run: {row.id}: {row.result}: {row.statement}", file=sys.stderr)
        else:
            print("proofs/REPORT.md is current")
    wrote(*written)
    return 0 if ok else 1
