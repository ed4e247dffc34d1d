"""Bootstrap CIs, Friedman/Wilcoxon with Bonferroni, Table I/II rendering and the Fig. 5a plot."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from twin.evaluation.row import EpisodeRow
from twin.trials.report import (
    main,
    results_table,
    scalability_points,
    significance_markdown,
    to_csv,
    to_markdown,
    write_report,
)
from twin.trials.results_io import ResultsWriter
from twin.trials.stats import bootstrap_ci, friedman, method_intervals, paired_matrix, wilcoxon_vs_reference


def r(episode: int, method: str, success: bool, mspl: float, k: int = 3, steps: int = 100) -> EpisodeRow:
    return EpisodeRow(
        episode_id=f"e{episode}", method=method, success=success, progress=1.0 if success else 0.0,
        mspl=mspl if success else 0.0, ppl=0.0, path_length_m=10.0, optimal_length_m=5.0, decision_steps=steps,
        sim_time_s=50.0, wall_time_s=0.1, error=None, num_targets=k,
    )


def ranked_rows(n: int = 40) -> list[EpisodeRow]:
    """finder beats vlfm beats random on every episode; MSPL strictly ordered too."""
    rng = np.random.default_rng(3)
    rows = []
    for e in range(n):
        base = rng.uniform(0.2, 0.5)
        rows += [r(e, "finder", True, base + 0.3), r(e, "vlfm", e % 2 == 0, base + 0.1), r(e, "random", False, 0.0)]
        rows.append(r(e, "oracle", True, 1.0))
    return rows


def test_bootstrap_ci_contains_the_mean_and_is_seeded() -> None:
    values = [0, 1, 1, 0, 1, 1, 1, 0, 1, 1]
    a = bootstrap_ci(values, np.random.default_rng(0))
    b = bootstrap_ci(values, np.random.default_rng(0))
    assert a == b
    assert a.mean == pytest.approx(0.7)
    assert 0.3 < a.low <= a.mean <= a.high <= 1.0
    const = bootstrap_ci([0.4] * 5, np.random.default_rng(1))
    assert const.low == const.high == pytest.approx(0.4)
    assert np.isnan(bootstrap_ci([], np.random.default_rng(0)).mean)


def test_method_intervals_do_not_depend_on_the_other_methods() -> None:
    rows = ranked_rows(20)
    alone = method_intervals([x for x in rows if x.method == "vlfm"], seed=5)["vlfm"]
    assert method_intervals(rows, seed=5)["vlfm"] == alone


def test_always_better_method_gets_small_bonferroni_p() -> None:
    rows = ranked_rows()
    f = friedman(rows, "mspl", ["finder", "vlfm", "random"])
    assert f.p_value < 1e-6 and f.n == 40
    results = {x.method: x for x in wilcoxon_vs_reference(rows, "mspl", ["finder", "vlfm", "random"])}
    assert results["vlfm"].p_value < 1e-6
    assert results["vlfm"].p_bonferroni == pytest.approx(min(1.0, 2 * results["vlfm"].p_value))
    assert results["vlfm"].mean_difference > 0
    sr = {x.method: x for x in wilcoxon_vs_reference(rows, "success", ["finder", "vlfm"], alternative="greater")}
    assert sr["vlfm"].p_value < 1e-3  # 20 of 40 episodes differ, all in finder's favour


def test_ties_give_p_one_without_nan() -> None:
    rows = [r(e, m, True, 0.5) for e in range(10) for m in ("finder", "a", "b")]
    f = friedman(rows, "mspl", ["finder", "a", "b"])
    assert (f.statistic, f.p_value) == (0.0, 1.0)
    pairs = wilcoxon_vs_reference(rows, "success", ["finder", "a", "b"])
    assert all(p.p_value == 1.0 and p.p_bonferroni == 1.0 for p in pairs)


def test_pairing_uses_only_common_episodes() -> None:
    rows = [r(0, "finder", True, 0.5), r(1, "finder", True, 0.6), r(1, "vlfm", False, 0.0)]
    ids, matrix = paired_matrix(rows, "mspl", ["finder", "vlfm"])
    assert ids == ["e1"] and matrix.tolist() == [[0.6, 0.0]]
    with pytest.raises(ValueError, match="no rows"):
        paired_matrix(rows, "mspl", ["finder", "cow"])


def test_table_one_layout_markdown_and_csv() -> None:
    rows = ranked_rows(10)
    table = results_table({"HM3D": rows, "MP3D": [x for x in rows if x.method != "vlfm"]},
                          ["random", "vlfm", "oracle", "finder"])
    md = to_markdown(table)
    assert md.splitlines()[0] == "| Methods | HM3D SR↑ | HM3D MSPL↑ | MP3D SR↑ | MP3D MSPL↑ |"
    vlfm_line = next(line for line in md.splitlines() if line.startswith("| vlfm"))
    assert vlfm_line.startswith("| vlfm | 50.0% [") and vlfm_line.endswith("| - | - |")
    assert "| oracle | 100.0% [100.0, 100.0] | 1.000 [1.000, 1.000]" in md
    csv_text = to_csv(table)
    assert csv_text.splitlines()[0] == "dataset,method,episodes,sr,sr_low,sr_high,mspl,mspl_low,mspl_high"
    assert len(csv_text.splitlines()) == 1 + 4 + 3


def test_table_two_layout_has_plain_columns() -> None:
    rows = [r(e, m, True, 0.4) for e in range(5) for m in ("finder w/o StO", "finder w/o OtO", "finder")]
    assert to_markdown(results_table({"": rows})).splitlines()[0] == "| Methods | SR↑ | MSPL↑ |"


def test_significance_markdown_excludes_oracle() -> None:
    text = significance_markdown(ranked_rows(12))
    assert "Friedman over 3 methods" in text and "finder vs vlfm" in text and "oracle" not in text


def test_scalability_points_and_plot(tmp_path: Path) -> None:
    rows = [r(k * 10 + i, "finder", True, 0.5, k=k, steps=60 * k + i) for k in range(1, 9) for i in range(4)]
    rows.append(r(999, "finder", False, 0.0, k=1, steps=500))  # failures do not count
    points = scalability_points(rows)
    assert [p.num_targets for p in points] == list(range(1, 9))
    assert points[0].mean_steps == pytest.approx(61.5) and points[0].successes == 4
    paths = write_report({"HM3D": rows}, tmp_path)
    png = tmp_path / "fig5a_HM3D.png"
    assert png in paths and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_writes_tables(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    results = tmp_path / "hm3d.jsonl"
    with ResultsWriter(results, fsync=False) as writer:
        for row in ranked_rows(8):
            writer.write(row)
    assert main(["--results", f"HM3D={results}", "--out", str(tmp_path / "out")]) == 0
    assert "table.md" in capsys.readouterr().out
    assert (tmp_path / "out" / "table.md").read_text(encoding="utf-8").startswith("| Methods | HM3D SR↑")


def test_splits_keep_tuning_and_reporting_houses_apart() -> None:
    from finder.errors import ConfigError
    from twin.trials.splits import SPLITS, split_seeds

    assert list(split_seeds("val", 3)) == [0, 1, 2] and list(split_seeds("test", 2, 5)) == [10005, 10006]
    assert not set(SPLITS["val"]) & set(SPLITS["test"])
    with pytest.raises(ConfigError, match="unknown split"):
        split_seeds("train", 1)
    with pytest.raises(ConfigError, match="has 10000 houses"):
        split_seeds("test", 2, 9_999)


def test_mcnemar_exact_counts_the_discordant_episodes() -> None:
    from twin.trials.stats import mcnemar_exact

    assert mcnemar_exact([True, True, True, False], [False, False, True, True]) == (2, 1, 1.0)
    assert mcnemar_exact([True] * 7 + [False], [False] * 8) == (7, 0, pytest.approx(2 * 0.5**7))
    assert mcnemar_exact([True, False], [True, False]) == (0, 0, 1.0)


def test_power_statements() -> None:
    from twin.trials.stats import detectable_sr_gap, min_discordant

    assert min_discordant(0.05) == 6  # 2 / 2^5 = 0.0625, 2 / 2^6 = 0.031
    assert min_discordant(0.05 / 4) == 8  # 2 / 2^7 = 0.0156 >= 0.0125, 2 / 2^8 = 0.0078
    # n = (1.96 sqrt(.3) + 0.8416 sqrt(.3 - g^2))^2 / g^2: g = 0.150 needs 102.3 pairs, g = 0.155 needs 95.6
    assert detectable_sr_gap(100, 0.3, 0.05) == pytest.approx(0.155)
    assert math.isnan(detectable_sr_gap(5, 0.1, 0.05))


def test_results_digest_ignores_wall_time_and_order() -> None:
    from twin.trials.results_io import results_digest

    a, b = r(1, "finder", True, 0.5), r(2, "finder", False, 0.0)
    slower = dataclasses.replace(a, wall_time_s=a.wall_time_s + 9.0)
    assert results_digest([a, b]) == results_digest([b, slower])
    assert results_digest([a, b]) != results_digest([a, dataclasses.replace(b, path_length_m=1.0)])
