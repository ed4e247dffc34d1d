"""Table I on real perception: each method under several detectors, on the episodes all of them ran.

Run: .venv/bin/python benchmarks/perception_gap.py perfect=out/t1real/perfect/results_semantic.jsonl \
         calibrated=out/t1real/calibrated/results_semantic.jsonl [ssd=...] [--methods finder vlfm ...]

The first detector is the reference (the ground-truth camera). Per method and detector: SR, MSPL,
progress, targets found / false claims, contacts per episode; per method, the SR each other detector
loses against the reference on the same episodes, by the exact McNemar test (uncorrected: read the
p-values as one comparison per method). Below it, each later detector against each earlier one but
the reference (with `calibrated` before `ssd`: does the error model fitted of SSD give SSD's episodes?).
The digest covers the counted rows' outcomes, not wall time; the code versions that wrote the rows
are listed, with a warning when there is more than one.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from twin.evaluation.row import EpisodeRow
from twin.trials.results_io import code_versions_line, latest_rows, read_results, results_digest
from twin.trials.stats import mcnemar_exact

RowKey = tuple[str, str, str]  # detector, method, episode


def paired(runs: dict[str, list[EpisodeRow]], methods: Sequence[str]) -> tuple[list[str], dict[RowKey, EpisodeRow]]:
    """The episodes every (detector, method) ran without a crash, and the rows by (detector, method, episode)."""
    rows = {(d, r.method, r.episode_id): r for d, rs in runs.items() for r in latest_rows(rs) if r.error is None}
    episodes = sorted({e for (_, _, e) in rows})
    return [e for e in episodes if all((d, m, e) in rows for d in runs for m in methods)], rows


def sr_text(rows: Sequence[EpisodeRow]) -> str:
    return f"{100.0 * sum(r.success for r in rows) / len(rows):.1f}%"


def sr_gap(base: Sequence[bool], other: Sequence[bool]) -> str:
    """The SR ``other`` loses against ``base`` on the same episodes, with the exact McNemar test."""
    lost, won, p = mcnemar_exact(base, other)
    return f"{100.0 * (lost - won) / len(base):+.1f} pts ({lost} lost, {won} gained; p = {p:.2g})"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", metavar="DETECTOR=FILE", help="a results file per detector")
    parser.add_argument("--methods", nargs="+", default=None, help="methods, in order (default: the first file's)")
    args = parser.parse_args()
    runs = {label: read_results(Path(path)) for label, path in (spec.split("=", 1) for spec in args.runs)}
    reference = next(iter(runs))
    methods = args.methods or list(dict.fromkeys(r.method for r in runs[reference]))
    episodes, rows = paired(runs, methods)
    if not episodes:
        print("no episode was run by every method under every detector")
        return 1
    counted = [rows[(d, m, e)] for d in runs for m in methods for e in episodes]
    print(f"{len(episodes)} paired episodes ({', '.join(e.split('-')[0] for e in episodes)}); "
          f"digest {results_digest(counted)}")
    print(code_versions_line(counted) + "\n")
    print("| Method | detector | SR | MSPL | progress | targets found / false claims | contacts / episode | "
          f"SR lost against {reference} (McNemar) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for method in methods:
        base = [rows[(reference, method, e)].success for e in episodes]
        for detector in runs:
            rs = [rows[(detector, method, e)] for e in episodes]
            n = len(rs)
            found, false = sum(len(r.found) for r in rs), sum(len(r.false_claims) for r in rs)
            gap = "" if detector == reference else sr_gap(base, [r.success for r in rs])
            print(f"| {method} | {detector} | {sr_text(rs)} | "
                  f"{sum(r.mspl for r in rs) / n:.3f} | {sum(r.progress for r in rs) / n:.2f} | {found} / {false} | "
                  f"{sum(r.contacts for r in rs) / n:.1f} | {gap} |")
    others = [d for d in runs if d != reference]
    for i, earlier in enumerate(others):
        for later in others[i + 1:]:
            print(f"\n| Method | SR {earlier} | SR {later} | SR lost by {later} against {earlier} (McNemar) | "
                  f"targets found {earlier} / {later} | false claims {earlier} / {later} |")
            print("| --- | --- | --- | --- | --- | --- |")
            for method in methods:
                a, b = ([rows[(d, method, e)] for e in episodes] for d in (earlier, later))
                print(f"| {method} | {sr_text(a)} | {sr_text(b)} | "
                      f"{sr_gap([r.success for r in a], [r.success for r in b])} | "
                      f"{sum(len(r.found) for r in a)} / {sum(len(r.found) for r in b)} | "
                      f"{sum(len(r.false_claims) for r in a)} / {sum(len(r.false_claims) for r in b)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
