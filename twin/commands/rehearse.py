"""``finder rehearse``: the twin configured like the paper's real deployment, against the ideal twin.

The rehearsal profile (paper V-D): the ``lab`` preset (the 121.5 m2 lounge / study / fireplace
building), 3, 4 and 5 targets drawn from the seven real-world targets, decisions at 2.5 Hz on frames
that arrive 0.4 s late (perception served from a remote GPU over the network), Kinect noise on,
Kobuki-like odometry drift on, the A* global planner with the dynamic-window controller. The
ideal profile is the same episodes with no latency, exact odometry and the OMPL planner. Every
trial reports success and path length; the tables compare the two profiles per number of targets.

``--world FILE.json`` rehearses in your own building instead (e.g. from ``finder world --from-ros-map``):
targets are then drawn from every category it holds, and a number of targets the building cannot hold
(fewer reachable categories) is left out with a note.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from finder.errors import ConfigError
from twin.commands.perception_options import add_perception_arguments, twin_episode_config
from twin.commands.world_files import add_world_argument
from twin.config_files import add_config_argument, override

if TYPE_CHECKING:
    from twin.episode.config import EpisodeConfig
    from twin.trials.execution import TrialTask

PROFILES = ("ideal", "rehearsal")
TARGET_COUNTS = (3, 4, 5)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("rehearse", help="run the sim-to-real rehearsal profile against the ideal twin")
    parser.add_argument("--trials", type=int, default=5, help="trials per number of targets and profile")
    parser.add_argument("--workers", type=int, default=2, help="parallel worker processes (1 = in-process)")
    parser.add_argument("--out", type=Path, default=Path("out/rehearse"), help="output directory")
    parser.add_argument("--seed", type=int, default=0, help="first trial seed (start pose and targets)")
    parser.add_argument("--latency", type=float, default=0.4, help="perception latency of the rehearsal (s)")
    add_perception_arguments(parser, rehearsal=True)
    parser.add_argument("--steps", type=int, default=None,
                        help="decision-step budget per trial (default: the config's, 1000 = 400 s)")
    add_world_argument(parser)
    add_config_argument(parser)
    parser.set_defaults(func=run)


def profile_config(profile: str, base: EpisodeConfig, latency_s: float) -> EpisodeConfig:
    """The episode config of a profile (``base`` carries the trial's seed and targets)."""
    from twin.sim.odometry import OdometryNoiseConfig

    if profile == "ideal":
        return override(base, {"method.planner": "ompl"})
    if profile == "rehearsal":
        return override(base, {"method.planner": "astar", "robot.perception_latency_s": latency_s,
                               "robot.turtlebot.odometry_noise": OdometryNoiseConfig.kobuki_like()})
    raise ConfigError(f"unknown profile {profile!r}; profiles: {', '.join(PROFILES)}")


def rehearsal_tasks(trials: int, first_seed: int, latency_s: float, steps: int | None,
                    base: EpisodeConfig | None = None, world_file: str | None = None,
                    target_counts: tuple[int, ...] = TARGET_COUNTS) -> list[TrialTask[EpisodeConfig]]:
    """The trials in the lab preset (targets from the paper's seven), or in ``world_file`` (any category)."""
    from finder.vocabulary import PAPER_TARGETS
    from twin.episode.config import EpisodeConfig
    from twin.trials.execution import TrialTask
    from twin.trials.provenance import config_hash
    from worlds.io import load_world, world_digest

    base_config = base if base is not None else EpisodeConfig()
    if world_file is None:
        world: dict[str, object] = {"world.preset": "lab", "world.file": None, "world.digest": None,
                                    "task.target_pool": PAPER_TARGETS}
    else:  # the digest: a file edited between a run and its resume is refused
        digest = world_digest(load_world(Path(world_file)))
        world = {"world.preset": None, "world.file": world_file, "world.digest": digest, "task.target_pool": None}
    tasks: list[TrialTask[EpisodeConfig]] = []
    for k in target_counts:
        for seed in range(first_seed, first_seed + trials):
            trial = override(base_config, {**world, "task.seed": seed, "task.n_targets": k,
                                           "task.max_decision_steps": steps or base_config.task.max_decision_steps})
            for profile in PROFILES:
                payload = profile_config(profile, trial, latency_s)
                tasks.append(TrialTask(f"{trial.world.name}-k{k}-s{seed:03d}", profile, seed=seed, num_targets=k,
                                       payload=payload, config_hash=config_hash(payload)))
    return tasks


def feasible_counts(trials: int, first_seed: int, world_file: str, base: EpisodeConfig) -> tuple[int, ...]:
    """The numbers of targets the world can hold: its first trial of each K builds (one sentence for those not)."""
    from twin.episode.scene import build_scene

    counts = []
    for k in TARGET_COUNTS:
        first = rehearsal_tasks(1, first_seed, 0.0, None, base, world_file, (k,))[0].payload
        try:
            if first is not None:
                build_scene(override(first, {"evaluation.compute_optimal": False}))
            counts.append(k)
        except ConfigError as error:
            print(f"rehearse: K={k} left out: {error}")
    if not counts:
        raise ConfigError(f"--world {world_file}: no trial can be drawn in this world (see above)")
    return tuple(counts)


def run(args: argparse.Namespace) -> int:
    from twin.commands.world_files import world_files
    from twin.trials.report import write_report
    from twin.trials.runner import RunnerConfig, run_trials
    from twin.trials.twin_tasks import run_twin_episode

    if args.trials < 1 or args.workers < 1 or (args.steps is not None and args.steps < 1) or args.latency < 0.0:
        raise ConfigError("--trials, --workers and --steps must be positive and --latency non-negative")
    runner = RunnerConfig(backend="process" if args.workers > 1 else "serial", workers=args.workers)
    # a rehearsal with a perfect detector rehearses nothing of the perception: ssd unless one is named
    base = twin_episode_config(args, default_detector="ssd")
    world_file = None if args.world is None else str(world_files(args.world)[0])
    counts = TARGET_COUNTS if world_file is None else feasible_counts(args.trials, args.seed, world_file, base)
    tasks = rehearsal_tasks(args.trials, args.seed, args.latency, args.steps, base, world_file, counts)
    args.out.mkdir(parents=True, exist_ok=True)
    results = args.out / "results.jsonl"
    report = run_trials(tasks, run_twin_episode, results, runner)
    print(f"ran {report.ran}, skipped {report.skipped} already done, {report.failed} failed -> {results}")
    wanted = {t.key for t in tasks}
    rows = [r for r in report.rows if r.key in wanted]  # the file may hold other worlds' trials too
    by_k = {f"K={k}": [r for r in rows if r.num_targets == k] for k in counts}
    trials_md = args.out / "trials.md"
    lines = ["| trial | profile | success | progress | path (m) | optimal (m) | decisions | error |",
             "|---|---|---|---|---|---|---|---|"]
    for row in sorted(rows, key=lambda r: (r.episode_id, r.method)):
        lines.append(f"| {row.episode_id} | {row.method} | {'yes' if row.success else 'no'} | {row.progress:.2f} | "
                     f"{row.path_length_m:.1f} | {row.optimal_length_m:.1f} | {row.decision_steps} | "
                     f"{row.error or ''} |")
    trials_md.write_text("\n".join(lines) + "\n", encoding="utf-8")
    for path in [trials_md, *write_report(by_k, args.out, methods=list(PROFILES), reference="rehearsal")]:
        print(f"wrote {path}")
    return 0
