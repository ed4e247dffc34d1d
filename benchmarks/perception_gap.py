"""Table I on real perception: each method under several detectors, on the episodes all of them ran.

Run: .venv/bin/python benchmarks/perception_gap.py perfect=out/t1real/perfect/results_semantic.jsonl \
         calibrated=out/t1real/calibrated/results_semantic.jsonl [ssd=...] [--methods finder vlfm ...]

The first detector is the reference (the ground-truth camera). Per method and detector: SR, MSPL,
progress, targets found / false claims, contacts per episode; per method, the SR each other detector
loses against the reference on the same episodes, by the exact McNemar test (uncorrected: read the
p-values as one comparison per method). The digest covers the counted rows' outcomes, not wall time.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from twin.evaluation.row import EpisodeRow
from twin.trials.results_io import latest_rows, read_results, results_digest
from twin.trials.stats import mcnemar_exact

RowKey = tuple[str, str, str]  # detector, method, episode


def paired(runs: dict[str, list[EpisodeRow]], methods: Sequence[str]) -> tuple[list[str], dict[RowKey, EpisodeRow]]:
    """The episodes every (detector, method) ran without a crash, and the rows by (detector, method, episode)."""
    rows = {(d, r.method, r.episode_id): r for d, rs in runs.items() for r in latest_rows(rs) if r.error is None}
    episodes = sorted({e for (_, _, e) in rows})
    return [e for e in episodes if all((d, m, e) in rows for d in runs for m in methods)], rows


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
          f"digest {results_digest(counted)}\n")
    print("| Method | detector | SR | MSPL | progress | targets found / false claims | contacts / episode | "
          f"SR lost against {reference} (McNemar) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for method in methods:
        base = [rows[(reference, method, e)].success for e in episodes]
        for detector in runs:
            rs = [rows[(detector, method, e)] for e in episodes]
            n = len(rs)
            found, false = sum(len(r.found) for r in rs), sum(len(r.false_claims) for r in rs)
            gap = ""
            if detector != reference:
                lost, won, p = mcnemar_exact(base, [r.success for r in rs])
                gap = f"{100.0 * (lost - won) / n:+.1f} pts ({lost} lost, {won} gained; p = {p:.2f})"
            print(f"| {method} | {detector} | {100.0 * sum(r.success for r in rs) / n:.1f}% | "
                  f"{sum(r.mspl for r in rs) / n:.3f} | {sum(r.progress for r in rs) / n:.2f} | {found} / {false} | "
                  f"{sum(r.contacts for r in rs) / n:.1f} | {gap} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
