"""``finder demo``: the scripted drive of the robot foundation (until the Finder agent lands).

Drives the TurtleBot2 around furniture-sized boxes in an empty room with Kinect noise and
odometry drift on, and writes a picture: true vs odometry path from above, and the last RGB and
depth frames.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from finder.types import Pose2D, VelocityCommand

# (linear m/s, angular rad/s, seconds): a look-around, then a loop 0.9 m inside the walls.
SIDE_S = 5.2 / 0.3
SCRIPT: tuple[tuple[float, float, float], ...] = ((0.0, 1.0, 2 * math.pi),) + (
    (0.3, 0.0, SIDE_S),
    (0.0, 1.0, math.pi / 2),
) * 4
BOXES: tuple[tuple[float, float, float, float, tuple[float, float, float, float]], ...] = (
    (1.2, 1.2, 0.9, 0.45, (0.55, 0.35, 0.2, 1.0)),  # x, y, width, height, colour
    (-1.3, 0.8, 0.6, 0.8, (0.2, 0.45, 0.3, 1.0)),
    (0.3, -1.3, 1.2, 0.5, (0.3, 0.3, 0.6, 1.0)),
    (-0.8, -0.9, 0.4, 1.2, (0.7, 0.7, 0.2, 1.0)),
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("demo", help="drive the robot through a scripted path and write a picture")
    parser.add_argument("--out", type=Path, default=Path("out/demo"), help="output directory")
    parser.add_argument("--seed", type=int, default=0, help="seed of sensor and odometry noise")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from twin.kinect import KinectConfig
    from twin.odometry import OdometryNoiseConfig
    from twin.robot import TurtleBot2, TurtleBot2Config
    from twin.scenery import add_box, add_empty_room
    from twin.sim import Simulation

    config = TurtleBot2Config(odometry_noise=OdometryNoiseConfig.kobuki_like(), kinect=KinectConfig())
    with Simulation() as sim:
        floor, _ = add_empty_room(sim, 7.0, 7.0)
        for x, y, width, height, rgba in BOXES:
            add_box(sim, (x, y, height / 2), (width / 2, width / 2, height / 2), rgba)
        start = Pose2D(-2.6, -2.6, 0.0)
        robot = TurtleBot2(sim, np.random.default_rng(args.seed), start, config, frozenset({floor}))
        truth, odom = [start], [start]
        for linear, angular, seconds in SCRIPT:
            robot.command_velocity(VelocityCommand(linear, angular))
            for _ in range(round(seconds / robot.control_period_s)):
                robot.tick()
                truth.append(robot.ground_truth_pose())
                odom.append(robot.odometry().pose)
        frame = robot.capture()
        contacts = robot.contact_ticks
        renderer = sim.renderer.name
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "demo.png"
    _plot(path, truth, odom, frame.rgb, frame.depth_m, renderer)
    drift = truth[-1].distance_to(odom[-1])
    print(
        f"drove {len(truth) - 1} control ticks ({contacts} in contact); odometry drift {drift:.3f} m; "
        f"renderer {renderer}; wrote {path}"
    )
    return 0


def _plot(
    path: Path, truth: list[Pose2D], odom: list[Pose2D], rgb: np.ndarray, depth_m: np.ndarray, renderer: str
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    ax = axes[0]
    ax.add_patch(Rectangle((-3.5, -3.5), 7.0, 7.0, fill=False, lw=3, color="0.3"))
    for x, y, width, _, rgba in BOXES:
        ax.add_patch(Rectangle((x - width / 2, y - width / 2), width, width, color=rgba[:3]))
    ax.plot([p.x_m for p in truth], [p.y_m for p in truth], "k-", label="true path")
    ax.plot([p.x_m for p in odom], [p.y_m for p in odom], "r--", label="wheel odometry")
    ax.set_aspect("equal")
    ax.set_title("TurtleBot2 scripted drive (top view, m)")
    ax.legend(loc="lower right")
    axes[1].imshow(rgb)
    axes[1].set_title(f"Kinect RGB ({renderer})")
    shown = axes[2].imshow(np.where(depth_m > 0, depth_m, np.nan), cmap="viridis")
    axes[2].set_title("Kinect depth (m), invalid blank")
    fig.colorbar(shown, ax=axes[2], fraction=0.04)
    for a in axes[1:]:
        a.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
