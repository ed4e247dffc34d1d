"""Does Finder's OtO channel (paper Eq. 5) say WHERE a target is, beyond how many objects are near?

    .venv/bin/python benchmarks/oto_signal.py [--houses 40] [--first 0] [--layout semantic|shuffled] [--json OUT]

Offline, no simulation: per generated house a fully observed ground-truth semantic map (1 on each
object's footprint, one channel per category), the target's own instances removed, then
V_OtO[t] = sum_i M_s[i] W[i, t] with W = MiniLM cosines (the episodes' cached embedder). Free
query cells (every 4th row/col) are positive when within 1.5 m of an instance of t. Each read-out
is scored by ROC AUC per (house, target); tables give the mean, a bootstrap 95% CI over pairs and
the mean per target. Finder's frontier read-out is the max of the unified map over explored cells
within floor(0.25 m / res) cells of the midpoint (finder/mapping/frontiers.py:38-39, 127, 199-207).
Disc read-outs with no evidence in reach (mean, top) take the house's neutral value (mean W of t
over all object cells), i.e. "no information". The shuffled layout is the control: the same
objects at random places, so co-occurrence cannot tell where t is.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage
from scipy.stats import rankdata

from finder.mapping.cooccurrence import CooccurrenceMatrix, oto_scores
from finder.mapping.grid import FREE, GridSpec
from finder.vocabulary import CATEGORY_NAMES, HM3D_TARGETS
from twin.episode.resources import text_embedder
from worlds.assets.catalog import primitive_catalog
from worlds.generator import GeneratorConfig, generate_world
from worlds.model import World
from worlds.occupancy import BlockingBand, ground_truth_grid, objects_mask, room_mask, world_grid_spec
from worlds.rules import ROOM_RULES

F = NDArray[np.float64]
RES_M, STRIDE, POS_M = 0.05, 4, 1.5
EVERY_HEIGHT = BlockingBand(low_m=-1e9, high_m=1e9)  # rasterise every object, not only blocking ones
READOUTS = ("oto_max_0.25", "oto_max_1.0", "oto_max_2.0", "density_2.0", "oto_mean_2.0", "oto_top_2.0", "room_prior")


def disc_reduce(img: F, radius_cells: int, op: str) -> F:
    """Exact max/sum over the disc dr^2 + dc^2 <= R^2 (Finder's disc), as 2R+1 shifted 1D row filters."""
    fill = -np.inf if op == "max" else 0.0
    out = np.full(img.shape, fill)
    h = img.shape[0]
    rows: dict[int, F] = {}
    for dr in range(-radius_cells, radius_cells + 1):
        size = 2 * math.isqrt(radius_cells * radius_cells - dr * dr) + 1
        if size not in rows:
            rows[size] = (ndimage.maximum_filter1d(img, size, axis=1, mode="constant", cval=-np.inf) if op == "max"
                          else ndimage.uniform_filter1d(img, size, axis=1, mode="constant", cval=0.0) * size)
        row = rows[size]
        src, dst = slice(max(0, dr), h + min(0, dr)), slice(max(0, -dr), h - max(0, dr))
        out[dst] = np.maximum(out[dst], row[src]) if op == "max" else out[dst] + row[src]  # out[r] reads row r+dr
    return out


def auc(pos: F, neg: F) -> float:
    """Rank-based ROC AUC, ties counted half."""
    ranks = rankdata(np.concatenate([pos, neg]))
    return float((ranks[: pos.size].sum() - pos.size * (pos.size + 1) / 2) / (pos.size * neg.size))


def rasterise(world: World, spec: GridSpec) -> dict[str, NDArray[np.bool_]]:
    """Per category, the cells whose centre lies in one of its objects' footprints (any height)."""
    cats = sorted({o.category for o in world.objects})
    masks = {c: objects_mask([o for o in world.objects if o.category == c], spec, EVERY_HEIGHT) for c in cats}
    return {c: m for c, m in masks.items() if m.any()}


def room_prior_map(world: World, spec: GridSpec, target: str) -> F:
    out = np.zeros(spec.shape)
    for room in world.rooms:
        cats = {c for g in ROOM_RULES.get(room.room_type, ()) for c in (*g.anchor, *(i.category for i in g.items))}
        out[room_mask(room, spec)] = float(target in cats)
    return out


def readout_maps(world: World, spec: GridSpec, masks: dict[str, NDArray[np.bool_]], t: str,
                 cooc: CooccurrenceMatrix) -> dict[str, F]:
    """Every read-out over the grid for target ``t``, its own instances removed from M_s."""
    labels = [lab for lab in masks if lab != t]
    sem = np.stack([masks[lab] for lab in labels]).astype(np.float32)  # M_s without t
    W = cooc.matrix(labels, [t])
    w = W[:, 0].astype(np.float64)
    oto = oto_scores(sem, W)[0].astype(np.float64)
    evidence = sem.sum(axis=0).astype(np.float64)
    neutral = float(oto.sum() / evidence.sum())  # mean W of t over all object cells of the house
    top_cell = np.full(spec.shape, -np.inf)
    for k in np.argsort(w):  # ascending, so the best label present in a cell wins
        top_cell[masks[labels[k]]] = w[k]
    ev_sum = disc_reduce(evidence, 40, "sum")
    top = disc_reduce(top_cell, 40, "max")
    return {
        "oto_max_0.25": disc_reduce(oto, 5, "max"),
        "oto_max_1.0": disc_reduce(oto, 20, "max"),
        "oto_max_2.0": disc_reduce(oto, 40, "max"),
        "density_2.0": disc_reduce((evidence > 0).astype(np.float64), 40, "sum"),
        "oto_mean_2.0": np.where(ev_sum > 1e-9, disc_reduce(oto, 40, "sum") / np.maximum(ev_sum, 1e-9), neutral),
        "oto_top_2.0": np.where(np.isfinite(top), top, neutral),
        "room_prior": room_prior_map(world, spec, t),
    }


def house_aucs(world: World, cooc: CooccurrenceMatrix) -> dict[str, dict[str, float]]:
    """{target: {read-out: AUC}} for the HM3D targets present in ``world`` (with both classes of query)."""
    spec = world_grid_spec(world, RES_M)
    masks = rasterise(world, spec)
    free = ground_truth_grid(world, RES_M).data == FREE
    rr, cc = np.indices(spec.shape)
    query = free & (rr % STRIDE == 0) & (cc % STRIDE == 0)
    out: dict[str, dict[str, float]] = {}
    for t in (t for t in HM3D_TARGETS if t in masks and len(masks) > 1):
        near = ndimage.distance_transform_edt(~masks[t]) * RES_M <= POS_M
        pos, neg = query & near, query & ~near
        if pos.any() and neg.any():
            out[t] = {name: auc(m[pos], m[neg]) for name, m in readout_maps(world, spec, masks, t, cooc).items()}
    return out


def bootstrap_ci(values: F, rng: np.random.Generator, n: int = 2000) -> tuple[float, float]:
    means = values[rng.integers(0, values.size, (n, values.size))].mean(axis=1)
    return float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def w_stats(cooc: CooccurrenceMatrix, labels: list[str]) -> tuple[list[list[str]], dict[str, float]]:
    """Top-5 labels per HM3D target, and quantiles of the cosines (labels x targets and all vocabulary pairs)."""
    W = cooc.matrix(labels, list(HM3D_TARGETS))
    rows = []
    for j, t in enumerate(HM3D_TARGETS):
        order = [i for i in np.argsort(-W[:, j]) if labels[i] != t][:5]
        rows.append([t, ", ".join(f"{labels[i]} {W[i, j]:.2f}" for i in order)])
    used = np.array([W[i, j] for i in range(len(labels)) for j, t in enumerate(HM3D_TARGETS) if labels[i] != t])
    full = cooc.matrix(list(CATEGORY_NAMES), list(CATEGORY_NAMES))
    pairs = full[np.triu_indices(len(CATEGORY_NAMES), 1)]
    stats = {}
    for name, v in (("labels_x_hm3d", used), ("vocab_pairs", pairs)):
        q25, q50, q75 = np.quantile(v, [0.25, 0.5, 0.75])
        stats.update({f"{name}_q25": float(q25), f"{name}_median": float(q50), f"{name}_q75": float(q75)})
    return rows, stats


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join([*lines, *("| " + " | ".join(r) + " |" for r in rows)])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--houses", type=int, default=40)
    ap.add_argument("--first", type=int, default=0, help="first world seed (val split: 0-9999)")
    ap.add_argument("--layout", choices=("semantic", "shuffled"), default="semantic")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    t0 = time.perf_counter()
    cooc = CooccurrenceMatrix(text_embedder("minilm"))
    catalog, config = primitive_catalog(), GeneratorConfig(layout=args.layout)
    pairs: list[tuple[int, str, dict[str, float]]] = []
    seen: set[str] = set()
    for seed in range(args.first, args.first + args.houses):
        world = generate_world(seed, config, catalog)
        seen.update(o.category for o in world.objects)
        pairs.extend((seed, t, a) for t, a in house_aucs(world, cooc).items())
    rng = np.random.default_rng(0)
    summary: dict[str, dict[str, float]] = {}
    rows = []
    for r in READOUTS:
        v = np.array([a[r] for _, _, a in pairs])
        lo, hi = bootstrap_ci(v, rng)
        summary[r] = {"mean": float(v.mean()), "ci_lo": lo, "ci_hi": hi, "frac_below_half": float((v < 0.5).mean())}
        rows.append([r, f"{v.mean():.3f}", f"[{lo:.3f}, {hi:.3f}]", f"{(v < 0.5).mean():.2f}"])
    print(f"## OtO signal: layout {args.layout}, houses {args.first}-{args.first + args.houses - 1}, "
          f"{len(pairs)} (house, target) pairs\n")
    print(table(["read-out", "mean AUC", "95% CI (bootstrap over pairs)", "frac pairs AUC<0.5"], rows) + "\n")
    per_target: dict[str, dict[str, float]] = {}
    trows = []
    for t in HM3D_TARGETS:
        sel = [a for _, tt, a in pairs if tt == t]
        if sel:
            per_target[t] = {r: float(np.mean([a[r] for a in sel])) for r in READOUTS}
            trows.append([t, str(len(sel)), *(f"{per_target[t][r]:.3f}" for r in READOUTS)])
    print(table(["target", "n", *READOUTS], trows) + "\n")
    top_rows, stats = w_stats(cooc, sorted(seen))
    print(table(["target", "top-5 labels by MiniLM cosine (labels seen in these houses)"], top_rows) + "\n")
    qs = ("q25", "median", "q75")
    srows = [[n, *(f"{stats[f'{n}_{q}']:.3f}" for q in qs)] for n in ("labels_x_hm3d", "vocab_pairs")]
    print(table(["cosine set", *qs], srows))
    print(f"\nwall time {time.perf_counter() - t0:.1f} s")
    if args.json:
        args.json.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "summary": summary,
                                         "per_target": per_target, "w_top5": top_rows, "w_stats": stats,
                                         "pairs": [{"seed": s, "target": t, **a} for s, t, a in pairs]}, indent=1))


if __name__ == "__main__":
    main()
