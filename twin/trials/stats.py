"""Statistics of a results table: seeded bootstrap CIs, Friedman and post-hoc Wilcoxon/Bonferroni (paper V.A).

Paired tests pair rows by ``episode_id``: only the episodes every compared method has a row for
are used (a method's failed rows count, as failures). Degenerate inputs never produce NaN p-values:
no variation at all (every block tied, or every paired difference zero) gives statistic 0 and p = 1.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy import stats as sps

from twin.evaluation.metrics import group_by_method
from twin.evaluation.row import EpisodeRow

FloatArray = NDArray[np.float64]
Metric = Literal["success", "mspl", "progress", "ppl"]
Alternative = Literal["two-sided", "greater", "less"]


@dataclass(frozen=True)
class ConfidenceInterval:
    mean: float
    low: float
    high: float
    level: float
    n: int


@dataclass(frozen=True)
class MethodIntervals:
    method: str
    sr: ConfidenceInterval
    mspl: ConfidenceInterval


@dataclass(frozen=True)
class SignificanceResult:
    statistic: float
    p_value: float
    n: int  # paired episodes


@dataclass(frozen=True)
class PairwiseResult:
    reference: str
    method: str
    statistic: float
    p_value: float
    p_bonferroni: float
    mean_difference: float  # reference minus method
    n: int


def metric_value(row: EpisodeRow, metric: Metric) -> float:
    return float(row.success) if metric == "success" else float(getattr(row, metric))


def bootstrap_ci(
    values: Sequence[float] | FloatArray, rng: np.random.Generator, *, n_resamples: int = 2000, level: float = 0.95
) -> ConfidenceInterval:
    """Percentile bootstrap of the mean. Empty input gives NaN bounds."""
    data = np.asarray(values, dtype=np.float64)
    if data.size == 0:
        return ConfidenceInterval(math.nan, math.nan, math.nan, level, 0)
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be in (0, 1), got {level}")
    means = data[rng.integers(0, data.size, size=(n_resamples, data.size))].mean(axis=1)
    tail = (1.0 - level) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return ConfidenceInterval(float(data.mean()), float(low), float(high), level, int(data.size))


def method_intervals(
    rows: Iterable[EpisodeRow], seed: int = 0, *, n_resamples: int = 2000, level: float = 0.95
) -> dict[str, MethodIntervals]:
    """SR and MSPL CIs per method; each method's stream is derived from (seed, method name), so adding a
    method does not change the others' intervals."""
    out: dict[str, MethodIntervals] = {}
    for method, items in group_by_method(rows).items():
        name_key = [int(b) for b in method.encode("utf-8")]
        rng = np.random.default_rng(np.random.SeedSequence([seed, *name_key]))
        sr = bootstrap_ci([metric_value(r, "success") for r in items], rng, n_resamples=n_resamples, level=level)
        mspl = bootstrap_ci([r.mspl for r in items], rng, n_resamples=n_resamples, level=level)
        out[method] = MethodIntervals(method, sr, mspl)
    return out


def paired_matrix(
    rows: Iterable[EpisodeRow], metric: Metric, methods: Sequence[str]
) -> tuple[list[str], FloatArray]:
    """(episode ids, (E, M) values) over the episodes that every method in ``methods`` has a row for."""
    grouped = group_by_method(rows)
    missing = [m for m in methods if m not in grouped]
    if missing:
        raise ValueError(f"no rows for methods {missing}")
    per_method = [{r.episode_id: metric_value(r, metric) for r in grouped[m]} for m in methods]
    common = sorted(set.intersection(*(set(d) for d in per_method))) if per_method else []
    matrix = np.array([[d[e] for d in per_method] for e in common], dtype=np.float64).reshape(len(common), len(methods))
    return common, matrix


def friedman(rows: Iterable[EpisodeRow], metric: Metric, methods: Sequence[str]) -> SignificanceResult:
    """Friedman test over >= 3 methods, blocks = episodes."""
    if len(methods) < 3:
        raise ValueError(f"the Friedman test needs at least 3 methods, got {len(methods)}")
    _, matrix = paired_matrix(rows, metric, methods)
    n = matrix.shape[0]
    if n < 2 or np.all(matrix == matrix[:, :1]):
        return SignificanceResult(0.0, 1.0, n)
    result = sps.friedmanchisquare(*matrix.T)
    statistic, p = float(result.statistic), float(result.pvalue)
    return SignificanceResult(statistic, p, n) if math.isfinite(p) else SignificanceResult(0.0, 1.0, n)


def wilcoxon_vs_reference(
    rows: Iterable[EpisodeRow],
    metric: Metric,
    methods: Sequence[str],
    *,
    reference: str = "finder",
    alternative: Alternative = "two-sided",
) -> list[PairwiseResult]:
    """Wilcoxon signed-rank of ``reference`` against each other method, Bonferroni over the comparisons.

    ``alternative='greater'`` tests that the reference is better. Zero differences are dropped
    (``zero_method='wilcox'``); all-zero differences give p = 1.
    """
    rows = list(rows)
    others = [m for m in methods if m != reference]
    out: list[PairwiseResult] = []
    for method in others:
        _, matrix = paired_matrix(rows, metric, [reference, method])
        diff = matrix[:, 0] - matrix[:, 1]
        mean_diff = float(diff.mean()) if diff.size else math.nan
        if not np.any(diff != 0.0):
            statistic, p = 0.0, 1.0
        else:
            result = sps.wilcoxon(diff, zero_method="wilcox", alternative=alternative)
            statistic, p = float(result.statistic), float(result.pvalue)
            if not math.isfinite(p):
                statistic, p = 0.0, 1.0
        out.append(PairwiseResult(reference, method, statistic, p, math.nan, mean_diff, int(diff.size)))
    m = len(out)
    return [
        PairwiseResult(r.reference, r.method, r.statistic, r.p_value, min(1.0, r.p_value * m), r.mean_difference, r.n)
        for r in out
    ]


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> tuple[int, int, float]:
    """Paired successes: (episodes only ``a`` solved, only ``b`` solved, two-sided exact p), the
    binomial test on the discordant episodes."""
    only_a = sum(x and not y for x, y in zip(a, b, strict=True))
    only_b = sum(y and not x for x, y in zip(a, b, strict=True))
    n = only_a + only_b
    return only_a, only_b, 1.0 if n == 0 else float(sps.binomtest(only_a, n, 0.5).pvalue)


def min_discordant(alpha: float) -> int:
    """The fewest discordant episodes, all one way, whose two-sided exact p is below ``alpha``."""
    d = 1
    while 2.0 * 0.5**d >= alpha:
        d += 1
    return d


def detectable_sr_gap(n: int, discordance: float, alpha: float, power: float = 0.8) -> float:
    """The smallest SR difference (in 0.005 steps) that McNemar's test detects at ``alpha`` with ``power``
    over ``n`` paired episodes of which a share ``discordance`` differ (normal approximation,
    n = (z_a sqrt(p_d) + z_b sqrt(p_d - gap^2))^2 / gap^2), and never below what the exact test can
    reach (``min_discordant`` episodes all one way); NaN when no gap up to ``discordance`` is detectable."""
    za, zb = float(sps.norm.ppf(1 - alpha / 2)), float(sps.norm.ppf(power))
    for step in range(1, int(discordance / 0.005 + 1e-9) + 1):
        gap = 0.005 * step
        if (za * math.sqrt(discordance) + zb * math.sqrt(max(discordance - gap**2, 0.0))) ** 2 / gap**2 <= n:
            return max(gap, min_discordant(alpha) / n)
    return math.nan
