"""``finder demo``: one Finder episode on a generated house (or ``--world FILE.json``) with 3 targets, drawn to a PNG.

The picture: the house from above (walls, objects, targets highlighted), the robot's true path,
where targets were declared found, the final frontiers, and the agent's unified score map.
``--record FILE.mcap`` keeps every decision step for Foxglove; ``--live`` serves the same channels
while the robot searches (a Foxglove WebSocket server, loopback unless ``--live-host`` says otherwise).
"""

from __future__ import annotations

import argparse
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from finder.errors import ConfigError
from finder.mapping.fusion import minmax_normalise
from twin.commands.perception_options import add_perception_arguments, twin_episode_config
from twin.commands.recording_options import add_recording_arguments, open_recording
from twin.commands.world_files import add_world_argument
from twin.config_files import add_config_argument

if TYPE_CHECKING:
    from finder.methods import AgentLike
    from finder.types import RgbdFrame
    from twin.episode.run import EpisodeTrace
    from twin.evaluation.row import EpisodeRow


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("demo", help="one Finder episode in a generated house or a world file, drawn")
    parser.add_argument("--out", type=Path, default=Path("out/demo"), help="output directory")
    parser.add_argument("--world-seed", type=int, default=None,
                        help="seed of the generated house (default: the config's, or 4 without one)")
    add_world_argument(parser)
    parser.add_argument("--seed", type=int, default=None, help="seed of start, targets and sensor noise")
    parser.add_argument("--targets", type=int, default=None, help="number of targets (default 3)")
    parser.add_argument("--steps", type=int, default=None,
                        help="decision-step budget (default: the config's, 1000 = 400 s)")
    add_config_argument(parser)
    add_recording_arguments(parser)
    parser.add_argument("--gif", action="store_true", help="also write demo.gif: the Kinect view at every decision")
    add_perception_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from twin.commands.world_files import world_files
    from twin.config_files import override
    from twin.episode.run import run_episode_traced

    if args.world is not None and args.world_seed is not None:
        raise ConfigError("--world runs in a world file: give it or --world-seed, not both")
    world_file = None if args.world is None else str(world_files(args.world)[0])
    default_house = args.world_seed is None and args.config is None and world_file is None
    world_seed = 4 if default_house else args.world_seed  # the demo's house
    config = twin_episode_config(args, {"world.seed": world_seed, "task.seed": args.seed,
                                        "task.n_targets": args.targets, "task.max_decision_steps": args.steps})
    if world_file is not None:  # instead of the config's world, whatever it was
        config = override(config, {"world.file": world_file, "world.preset": None, "world.digest": None})
    watcher = _Watcher(keep_frames=args.gif)
    with ExitStack() as stack:
        result, trace = run_episode_traced(config, open_recording(stack, args), watcher)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "demo.png"
    _plot(path, result, trace, watcher.per_target)
    if args.gif:
        gif = args.out / "demo.gif"
        watcher.write_gif(gif)
        print(f"wrote {gif}")
    print(
        f"targets {', '.join(result.targets)}; found {len(result.found)}/{len(result.targets)} "
        f"({', '.join(result.found) or 'none'}); success {result.success}; path {result.path_length_m:.1f} m, "
        f"optimal {result.optimal_length_m:.1f} m, MSPL {result.mspl}; {result.decision_steps} decisions, "
        f"{result.sim_time_s:.0f} s simulated in {result.wall_time_s:.1f} s; stop: {result.stop_reason}; wrote {path}"
    )
    return 0


class _Watcher:
    """Keeps the per-target score maps of the last decision that still had targets, and the frames."""

    def __init__(self, keep_frames: bool) -> None:
        self.keep_frames = keep_frames
        self.frames: list[np.ndarray] = []
        self.per_target: dict[str, np.ndarray] = {}  # target -> its StO + OtO channels while it was searched

    def __call__(self, agent: AgentLike, frame: RgbdFrame | None) -> None:
        maps = agent.maps
        if maps is not None and maps.targets:
            sums = np.zeros((len(maps.targets), *maps.spec.shape), dtype=np.float32)
            for family in (maps.scene.values, maps.oto()):
                if family.shape[0]:
                    sums += minmax_normalise(family)[0]
            self.per_target.update(zip(maps.targets, sums, strict=True))
        if self.keep_frames and frame is not None:
            self.frames.append(frame.rgb)

    def write_gif(self, path: Path) -> None:
        from PIL import Image

        images = [Image.fromarray(f) for f in self.frames] or [Image.new("RGB", (8, 8))]
        images[0].save(path, save_all=True, append_images=images[1:], duration=400, loop=0)


def _plot(path: Path, result: EpisodeRow, trace: EpisodeTrace, per_target: dict[str, np.ndarray]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    from worlds.geometry2d import wall_corners
    from worlds.occupancy import object_footprint

    world = trace.world
    n_targets = len(per_target)
    fig = plt.figure(figsize=(15, 7 + 3.6 * (n_targets > 0)))
    grid_spec = fig.add_gridspec(2 if n_targets else 1, max(n_targets, 2), height_ratios=[2, 1] if n_targets else [1])
    half = max(n_targets, 2) // 2
    axes = [fig.add_subplot(grid_spec[0, :half]), fig.add_subplot(grid_spec[0, half:])]
    ax = axes[0]
    for wall in world.walls:
        ax.add_patch(Polygon(wall_corners(wall), closed=True, color="0.35"))
    for door in world.doors:
        ax.plot(door.center_x_m, door.center_y_m, "s", color="white", ms=6, mec="0.6")
    for obj in world.objects:
        is_target = obj.category in result.targets
        ax.add_patch(Polygon(object_footprint(obj), closed=True, alpha=0.9 if is_target else 0.35,
                             color="tab:orange" if is_target else "tab:blue"))
        if is_target:
            ax.annotate(obj.category, (obj.pose.x_m, obj.pose.y_m), fontsize=7, ha="center")
    xs = [p.x_m for p in trace.true_path]
    ys = [p.y_m for p in trace.true_path]
    ax.plot(xs, ys, "k-", lw=1.2, label="true path")
    ax.plot(trace.start.x_m, trace.start.y_m, "go", ms=9, label="start")
    for label, pose in trace.found_at:
        ax.plot(pose.x_m, pose.y_m, "r*", ms=14)
        ax.annotate(f"found {label}", (pose.x_m, pose.y_m), color="red", fontsize=8, xytext=(4, 4),
                    textcoords="offset points")
    for f in trace.agent.frontiers:
        ax.plot(f.x_m, f.y_m, "m^", ms=6)
    ax.plot([], [], "m^", label="frontiers (last decision)")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"Finder, world {result.world_seed}: found {len(result.found)}/{len(result.targets)}, "
                 f"path {result.path_length_m:.1f} m (optimal {result.optimal_length_m:.1f} m)")
    maps = trace.maps
    assert maps is not None, "the demo runs a map-building method"
    spec = maps.spec
    extent = (spec.origin_x_m, spec.max_x_m, spec.origin_y_m, spec.max_y_m)
    grid = maps.occupancy_grid().data
    unified = np.ma.masked_where((grid < 0) | (grid >= 50), maps.unified())
    axes[1].imshow(np.where(grid < 0, 0.5, np.where(grid >= 50, 0.0, 1.0)), cmap="gray", origin="lower",
                   extent=extent, vmin=0, vmax=1)
    shown = axes[1].imshow(unified, cmap="inferno", origin="lower", extent=extent, alpha=0.8)
    axes[1].plot(xs, ys, "c-", lw=0.8)
    axes[1].set_title("agent's occupancy map and unified score map (remaining targets) at the end")
    fig.colorbar(shown, ax=axes[1], fraction=0.04)
    for j, (target, channels) in enumerate(per_target.items()):
        sub = fig.add_subplot(grid_spec[1, j])
        sub.imshow(np.ma.masked_where(grid < 0, channels), cmap="viridis", origin="lower", extent=extent)
        sub.set_title(f"{target}: normalised StO + OtO, last decision before it was found", fontsize=8)
        sub.set_xticks([])
        sub.set_yticks([])
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
