"""``finder bench``: the paper's comparisons measured in the twin.

Suites: ``table1`` (Table I methods), ``ablation`` (Table II), ``scale`` (Fig. 5a: Finder with 1-8
targets), ``smoke`` (every method, a couple of short episodes: the CI check). ``table1`` and
``ablation`` run the episodes of an episode dataset (``--dataset``; default the shipped
``houses-v1-<layout>``): episodes ``--seed`` .. ``--seed + --episodes - 1`` of its ``--split``
(``val``: tune here; ``test``: report here). ``scale`` and ``smoke`` draw theirs from the split's
house seeds (world seed = the split's first + ``--seed`` + i) with targets from the HM3D ObjectNav
categories (the scale suite adds the paper's real-world targets to reach 8). Every method runs the
same episodes, so rows pair by episode id. Results are appended to ``OUT/results_<layout>.jsonl``
(shared by the suites, so Table I and Table II reuse each other's Finder rows; a rerun resumes), then
the tables, statistics and figures of the suite are written to ``OUT/<suite>/``.

``--world FILE.json|DIR`` runs table1 / ablation in given world files instead (your building, e.g.
from ``finder world --from-ros-map``): ``--episodes`` episodes in each (episode seeds ``--seed`` ..),
3 targets drawn from the HM3D categories each world holds, rows in ``OUT/results_world.jsonl``.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from finder.errors import ConfigError
from twin.commands.perception_options import add_perception_arguments, twin_episode_config
from twin.commands.world_files import add_world_argument
from twin.config_files import add_config_argument, override

if TYPE_CHECKING:
    from twin.episode.config import EpisodeConfig
    from twin.trials.dataset import EpisodeDataset
    from twin.trials.execution import TrialTask

SUITES = ("table1", "ablation", "scale", "smoke")
DATASET_SUITES = ("table1", "ablation")  # K = 3 episodes from an episode dataset
DEFAULT_DATASET = "houses-v1"  # primitive furniture
DEFAULT_FURNISHED_DATASET = "furnished-v1"  # real Sweet Home 3D furniture: what a real detector needs
LAYOUTS = ("semantic", "shuffled")


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("bench", help="run a benchmark suite and write tables, statistics and figures")
    parser.add_argument("--suite", choices=SUITES, default="table1", help="which comparison to run")
    parser.add_argument("--episodes", type=int, default=30,
                        help="episodes (houses) per method (per K for scale; per world file with --world)")
    parser.add_argument("--workers", type=int, default=2,
                        help="parallel workers: processes, or the CPUs of a local Ray runtime (1 = in-process)")
    parser.add_argument("--backend", choices=("serial", "process", "ray"), default=None,
                        help="where episodes run (default: process with --workers > 1, else serial)")
    parser.add_argument("--address", default=None,
                        help="with --backend ray: the cluster to join ('auto', HOST:6379 or ray://HOST:10001)")
    parser.add_argument("--out", type=Path, default=Path("out/bench"), help="output directory")
    parser.add_argument("--layout", choices=(*LAYOUTS, "both"), default="semantic",
                        help="furnishing layout; 'both' reports semantic and shuffled side by side")
    parser.add_argument("--steps", type=int, default=None,
                        help="decision-step budget per episode (default: the config's, 1000 = 400 s)")
    parser.add_argument("--split", choices=("val", "test"), default="val",
                        help="houses to run: val (seeds 0-9999, tuned on) or test (10000-19999, report only)")
    parser.add_argument("--seed", type=int, default=0, help="first episode within the split (an offset)")
    parser.add_argument("--dataset", default=None, metavar="NAME|FILE",
                        help="episode dataset of table1/ablation: a file, or a shipped name (default houses-v1, "
                             "whose -semantic / -shuffled file follows --layout)")
    add_world_argument(parser, folder=True)
    parser.add_argument("--methods", nargs="*", help="override the suite's methods")
    parser.add_argument("--kinect", default=None, metavar="WxH",
                        help="Kinect resolution the agent sees (default: the config's, 320x240)")
    parser.add_argument("--timeout", type=float, default=900.0, help="per-episode time limit (s)")
    parser.add_argument("--retry-failed", action="store_true",
                        help="rerun the episodes whose stored row failed (an error or a timeout); the new row "
                             "supersedes it in the tables")
    add_perception_arguments(parser)
    add_config_argument(parser)
    parser.set_defaults(func=run)


def suite_methods(suite: str) -> tuple[str, ...]:
    from finder.method_config import METHODS, methods_in

    if suite == "table1":
        return methods_in("table1")
    if suite == "ablation":
        return methods_in("ablation")
    if suite == "scale":
        return ("finder",)
    return tuple(METHODS)


def parse_resolution(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"--kinect must look like 320x240, got {text!r}") from None
    return width, height


def dataset_for(name: str | None, layout: str, assets: str = "primitive") -> EpisodeDataset:
    """The dataset file or shipped name; a bare shipped family (``houses-v1``) takes the layout's file. The
    default is the shipped family of the asked furniture (``assets``: real furniture -> furnished-v1)."""
    from twin.trials.dataset import SHIPPED_DIR, load_dataset

    name = name or (DEFAULT_DATASET if assets == "primitive" else DEFAULT_FURNISHED_DATASET)
    family_file = SHIPPED_DIR / f"{name}-{layout}.json"
    if name == DEFAULT_FURNISHED_DATASET and not family_file.exists():
        raise ConfigError(f"{DEFAULT_FURNISHED_DATASET} holds semantic houses only; make a shuffled one with "
                          f"`finder dataset --make NAME --layout {layout} --assets sh3d --out FILE`")
    dataset = load_dataset(family_file if family_file.exists() else name)
    if dataset.layout != layout:
        raise ConfigError(
            f"dataset {dataset.name!r} holds {dataset.layout} houses: run it with --layout {dataset.layout}"
        )
    generated = any(e.world_file is None for episodes in dataset.splits.values() for e in episodes)
    if assets != "primitive" and dataset.assets == "primitive" and generated:  # world files keep their furniture
        raise ConfigError(f"dataset {dataset.name!r} holds houses generated with primitive furniture, not the real "
                          f"furniture asked for (--assets, or a calibrated or real detector): run the "
                          f"{DEFAULT_FURNISHED_DATASET} dataset (their default)")
    return dataset


def _run_settings(base: EpisodeConfig | None, steps: int | None, kinect_px: tuple[int, int] | None,
                  changes: dict[str, object]) -> EpisodeConfig:
    """``base`` (or the defaults) with the command line's budget and Kinect resolution, and ``changes``."""
    from twin.episode.config import EpisodeConfig

    changes = dict(changes)
    if steps is not None:
        changes["task.max_decision_steps"] = steps
    if kinect_px is not None:
        changes["robot.turtlebot.kinect.width_px"], changes["robot.turtlebot.kinect.height_px"] = kinect_px
    return override(base if base is not None else EpisodeConfig(), changes)


def suite_tasks(suite: str, episodes: int, layout: str, steps: int | None, first_seed: int, methods: Sequence[str],
                kinect_px: tuple[int, int] | None = None, base: EpisodeConfig | None = None, split: str = "val",
                dataset: str | None = None) -> list[TrialTask[EpisodeConfig]]:
    """The suite's ``TrialTask`` list: one house per episode, the same episodes for every method."""
    from finder.vocabulary import HM3D_TARGETS, PAPER_TARGETS
    from twin.trials.splits import split_seeds
    from twin.trials.twin_tasks import episode_tasks, twin_tasks

    base = _run_settings(base, steps, kinect_px, {"world.generator.layout": layout})
    if suite in DATASET_SUITES:
        chosen = dataset_for(dataset, layout, base.world.assets)
        return episode_tasks(chosen.configs(split, base, episodes, first_seed), methods)
    if dataset is not None:
        raise ConfigError(
            f"the {suite} suite draws its own episodes from house seeds; --dataset is for table1 and ablation"
        )
    worlds = split_seeds(split, episodes, first_seed)
    if suite == "smoke":
        base = override(base, {"task.max_decision_steps": min(base.task.max_decision_steps, 40)})
        return twin_tasks(worlds, 1, methods, n_targets=1, base_config=base)
    base = override(base, {"task.target_pool": HM3D_TARGETS + PAPER_TARGETS})  # the scale suite
    return [t for k in range(1, 9) for t in twin_tasks(worlds, 1, methods, n_targets=k, base_config=base)]


def world_tasks(files: Sequence[Path], episodes: int, first_seed: int, steps: int | None, methods: Sequence[str],
                kinect_px: tuple[int, int] | None = None, base: EpisodeConfig | None = None,
                ) -> list[TrialTask[EpisodeConfig]]:
    """``episodes`` episodes (seeds ``first_seed`` ..) in each world file, the same for every method. Each
    episode records its file's digest, so a file edited between a run and its resume is refused."""
    from twin.trials.twin_tasks import episode_tasks
    from worlds.io import load_world, world_digest

    base = _run_settings(base, steps, kinect_px, {"world.preset": None})
    configs = [override(base, {"world.file": str(f), "world.digest": world_digest(load_world(f)), "task.seed": s})
               for f in files for s in range(first_seed, first_seed + episodes)]
    names = [Path(f).stem for f in files]
    if len(set(names)) != len(names):
        raise ConfigError(f"--world: two world files share a name ({sorted(names)}): episodes are named by it")
    return episode_tasks(configs, methods)


def check_worlds(task_lists: Iterable[Sequence[TrialTask[EpisodeConfig]]]) -> None:
    """Build the first episode of each layout and of each world file before anything runs: a dataset the
    generator no longer matches, a missing or edited file, a world without three reachable targets is one
    error, not a failed row for each of its episodes."""
    from twin.episode.scene import build_scene

    for tasks in task_lists:
        seen: set[str | None] = set()
        for task in tasks:
            if task.payload is not None and task.payload.world.file not in seen:
                seen.add(task.payload.world.file)
                build_scene(override(task.payload, {"evaluation.compute_optimal": False}))


def run(args: argparse.Namespace) -> int:
    from twin.commands.world_files import world_files
    from twin.trials.report import write_report
    from twin.trials.runner import Backend, RunnerConfig, run_trials
    from twin.trials.twin_tasks import run_twin_episode

    if args.episodes < 1 or args.workers < 1 or (args.steps is not None and args.steps < 1):
        raise ConfigError("--episodes, --workers and --steps must be positive")
    kinect_px = None if args.kinect is None else parse_resolution(args.kinect)
    base = twin_episode_config(args)
    methods = tuple(args.methods) if args.methods else suite_methods(args.suite)
    layouts = LAYOUTS if args.layout == "both" else (args.layout,)
    backend: Backend = args.backend or ("process" if args.workers > 1 else "serial")
    if args.address is not None and backend != "ray":
        raise ConfigError("--address joins a Ray cluster: give --backend ray with it")
    runner = RunnerConfig(backend=backend, workers=args.workers, address=args.address, timeout_s=args.timeout,
                          retry_failed=args.retry_failed)
    # every argument is checked before a file is written
    if args.world is not None:
        if args.suite not in DATASET_SUITES or args.dataset is not None:
            raise ConfigError("--world runs the table1 or ablation suite in world files, without --dataset")
        files = world_files(args.world, folder=True)
        tasks_by_layout = {"world": world_tasks(files, args.episodes, args.seed, args.steps, methods, kinect_px, base)}
    else:
        tasks_by_layout = {layout: suite_tasks(args.suite, args.episodes, layout, args.steps, args.seed, methods,
                                               kinect_px, base, args.split, args.dataset)
                           for layout in layouts}
    if args.suite in DATASET_SUITES:
        check_worlds(tasks_by_layout.values())
    args.out.mkdir(parents=True, exist_ok=True)
    datasets = {}
    for layout, tasks in tasks_by_layout.items():
        first = tasks[0].payload
        if first is not None:
            print(f"{layout}: {len(tasks) // len(methods)} episodes x {len(methods)} methods, budget "
                  f"{first.task.max_decision_steps} decision steps = {first.budget_s:.0f} s simulated, on {backend}")
        results = args.out / f"results_{layout}.jsonl"  # shared by the suites: rows are keyed by (episode, method)
        report = run_trials(tasks, run_twin_episode, results, runner)
        print(f"{layout}: ran {report.ran}, skipped {report.skipped} already done, {report.failed} failed -> {results}")
        wanted = {(t.episode_id, t.method) for t in tasks}
        datasets[layout] = [r for r in report.rows if (r.episode_id, r.method) in wanted]
    reference = "finder" if "finder" in methods else methods[0]
    out = args.out / args.suite
    for path in write_report(datasets, out, methods=list(methods), reference=reference, seed=args.seed):
        print(f"wrote {path}")
    return 0
