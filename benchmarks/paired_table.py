"""A paired comparison table from results files: SR and MSPL with CIs, paired tests and the table's power.

Run: .venv/bin/python benchmarks/paired_table.py out/test1000/results_semantic.jsonl [more files]
         [--rename FILE_INDEX:METHOD=LABEL ...] [--reference finder] [--steps 500 1000]

Rows pair by episode id; only episodes every listed method ran (without a crash) count, and the
table says how many. Per method: SR and MSPL with bootstrap 95% CIs, progress, mean path and
decision steps, the episodes with a false claim (at least one target declared found outside the
success distance), and SR at each ``--steps`` budget no larger than the run's (an episode is, step
for step, the start of the same episode at a larger budget); below the table, each method's failures
by why they ended (``all_found (false claim)``: every target declared found, one or more wrongly).
Against ``--reference``: SR by the exact McNemar test (two-sided binomial on the discordant
episodes), MSPL by the Wilcoxon signed-rank test, both Bonferroni-corrected over the comparisons.
Power: the fewest discordant episodes, all one way, that reach the corrected p < 0.05, and the
smallest SR gap detectable with 80% power at the observed discordance (normal approximation to
McNemar). The digest covers every field of the
counted rows but wall time, so two runs that agree print the same digest; the code versions that
wrote them are listed, with a warning when there is more than one.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections import Counter
from pathlib import Path

import numpy as np
from scipy import stats as sps

from finder.types import StopReason
from twin.evaluation.row import EpisodeRow
from twin.trials.results_io import code_versions_line, latest_rows, read_results, results_digest
from twin.trials.stats import bootstrap_ci, detectable_sr_gap, mcnemar_exact, min_discordant


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", type=Path, nargs="+")
    parser.add_argument("--rename", nargs="*", default=[], metavar="I:METHOD=LABEL",
                        help="label METHOD's rows of the I-th file (0-based) LABEL")
    parser.add_argument("--reference", default="finder")
    parser.add_argument("--methods", nargs="*", help="methods to show, in order (default: all)")
    parser.add_argument("--steps", type=int, nargs="*", default=[])
    args = parser.parse_args()
    renames: dict[tuple[int, str], str] = {}
    for item in args.rename:
        index, _, rest = item.partition(":")
        method, _, label = rest.partition("=")
        renames[(int(index), method)] = label
    rows: list[EpisodeRow] = []
    for i, path in enumerate(args.results):
        for r in latest_rows(read_results(path)):
            rows.append(dataclasses.replace(r, method=renames.get((i, r.method), r.method)))
    methods = args.methods or list(dict.fromkeys(r.method for r in rows))
    by = {m: {r.episode_id: r for r in rows if r.method == m} for m in methods}
    crashed = sum(r.failed for m in methods for r in by[m].values())
    if not methods:
        raise SystemExit("no rows in the results files")
    common = sorted(set.intersection(*(set(e for e, r in by[m].items() if not r.failed) for m in methods)))
    if not common:
        raise SystemExit(f"no episode has a row of every method {methods}")
    counted = [by[m][e] for m in methods for e in common]
    print(f"{len(common)} paired episodes, {len(methods)} methods ({crashed} crashed rows left out); "
          f"digest {results_digest(counted)}")
    print(code_versions_line(counted) + "\n")
    rng = np.random.default_rng(0)
    budget_cols = "".join(f" SR @{s} |" for s in args.steps)
    print(f"| Method | SR |{budget_cols} MSPL | progress | path (m) | decision steps | episodes with a false claim |")
    print("| --- | --- |" + " --- |" * len(args.steps) + " --- | --- | --- | --- | --- |")
    for m in methods:
        mine = [by[m][e] for e in common]
        sr = bootstrap_ci([float(r.success) for r in mine], rng)
        mspl = bootstrap_ci([r.mspl for r in mine], rng)
        at = "".join(f" {100 * np.mean([r.success and r.decision_steps <= s for r in mine]):.1f}% |"
                     for s in args.steps)
        print(f"| {m} | {100 * sr.mean:.1f}% [{100 * sr.low:.1f}, {100 * sr.high:.1f}] |{at} "
              f"{mspl.mean:.3f} [{mspl.low:.3f}, {mspl.high:.3f}] | {np.mean([r.progress for r in mine]):.2f} | "
              f"{np.mean([r.path_length_m for r in mine]):.1f} | {np.mean([r.decision_steps for r in mine]):.0f} | "
              f"{sum(bool(r.false_claims) for r in mine)} |")
    print("\nFailures by why they ended:")
    for m in methods:
        ends = Counter(_why_failed(by[m][e]) for e in common if not by[m][e].success)
        print(f"- {m}: " + (", ".join(f"{n} {why}" for why, n in sorted(ends.items())) or "none"))
    others = [m for m in methods if m != args.reference]
    if args.reference not in methods or not others:
        return 0
    alpha = 0.05 / len(others)
    print(f"\n{args.reference} against each (Bonferroni over {len(others)}: p x {len(others)}):")
    ref = [by[args.reference][e] for e in common]
    for m in others:
        mine = [by[m][e] for e in common]
        only_ref, only_other, p_sr = mcnemar_exact([r.success for r in ref], [r.success for r in mine])
        diff = np.array([a.mspl - b.mspl for a, b in zip(ref, mine, strict=True)])
        p_mspl = 1.0 if not np.any(diff) else float(sps.wilcoxon(diff, zero_method="wilcox").pvalue)
        gap = detectable_sr_gap(len(common), (only_ref + only_other) / len(common), alpha)
        sr_ref, sr_other = 100 * np.mean([r.success for r in ref]), 100 * np.mean([r.success for r in mine])
        print(f"- {m}: SR {sr_ref:.1f}% vs {sr_other:.1f}%"
              f" ({only_ref} only {args.reference}, {only_other} only {m}), p = {min(1.0, p_sr * len(others)):.2g};"
              f" MSPL {diff.mean():+.3f}, p = {min(1.0, p_mspl * len(others)):.2g};"
              f" detectable SR gap (80% power) " + (f"{100 * gap:.0f} points" if math.isfinite(gap) else
                                                    "none at this discordance"))
    print(f"\nPower: with {len(common)} pairs a SR difference needs >= {min_discordant(alpha)} discordant episodes, "
          f"all one way, to reach p < 0.05 after Bonferroni over {len(others)}.")
    return 0


def _why_failed(row: EpisodeRow) -> str:
    if row.stop_reason is None:
        return "unknown"  # a row written before rows carried their stop reason
    if row.stop_reason is StopReason.ALL_FOUND:
        return "all_found (false claim)"
    return row.stop_reason.value


if __name__ == "__main__":
    raise SystemExit(main())
