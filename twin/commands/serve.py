"""``finder serve``: one twin episode behind a rosbridge v2 server (for ``finder run --robot ws://HOST:PORT``)
or, with ``--transport ros2``, as a ROS 2 node on the DDS graph (for ``finder run --robot ros2``, rviz2,
``ros2 bag`` or any rclpy node of ROS_DOMAIN_ID).

The twin's TurtleBot2 publishes and listens on a real TurtleBot2's topics (:mod:`twin.ros.served_twin`;
over ROS 2 kobuki_ros's names, :meth:`finder.ros.topics.RosTopics.ros2_defaults`); the method runs
elsewhere and reaches it as it would reach the robot. Without ``--config`` the world
is furnished for the real detector ``finder run`` uses by default (SSD: Sweet Home 3D furniture and
the EGL renderer). On start the command prints the URL, the episode's targets and map bounds and the
``finder run`` line to use; it serves until the method reports it is done or the budget of simulated
time is spent, then writes the results row to ``OUT/results.jsonl``. Ctrl-C ends the episode early
and writes the row so far (a second Ctrl-C quits at once). Binds 127.0.0.1 unless ``--host`` says.
"""

from __future__ import annotations

import argparse
import logging
import signal
import socket
import threading
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from finder.errors import ConfigError
from twin.commands.perception_options import add_assets_argument
from twin.commands.world_files import add_world_argument
from twin.config_files import add_config_argument

if TYPE_CHECKING:
    from finder.ros.topics import RosTopics
    from twin.episode.config import EpisodeConfig
    from twin.ros.ros2_server import Ros2Server
    from twin.ros.rosbridge_server import RosbridgeServer
    from twin.ros.served_twin import ServedTwin

DEFAULT_HOUSE_SEED = 4  # the demo's house


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("serve", help="serve one twin episode over rosbridge or ROS 2 (for `finder run "
                                                 "--robot`)")
    parser.add_argument("--transport", choices=("rosbridge", "ros2"), default="rosbridge",
                        help="rosbridge v2 over WebSocket (default; a ROS 1 robot's door) or ros2: a native ROS 2 node "
                             "on ROS_DOMAIN_ID (the 'ros2' extra)")
    parser.add_argument("--host", default="127.0.0.1",
                        help="rosbridge: address to bind (default 127.0.0.1: this machine only; 0.0.0.0: every "
                             "interface); ros2: ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE say who can see it")
    parser.add_argument("--port", type=int, default=9090,
                        help="rosbridge: port (default 9090, rosbridge's; 0: any free port)")
    parser.add_argument("--lockstep", action="store_true",
                        help="deterministic: one control period per velocity message (CI), not real time")
    add_config_argument(parser)
    add_world_argument(parser)
    parser.add_argument("--world-seed", type=int, default=None,
                        help=f"seed of the generated house (default: the config's, or {DEFAULT_HOUSE_SEED} without "
                             "one)")
    parser.add_argument("--seed", type=int, default=None, help="seed of start, targets and sensor noise")
    parser.add_argument("--targets", nargs="+", default=None, metavar="N|CATEGORY",
                        help="how many targets to draw (one number) or which categories (default: the config's, 3)")
    parser.add_argument("--steps", type=int, default=None,
                        help="decision-step budget, served as simulated time (default: the config's, 1000 = 400 s)")
    add_assets_argument(parser)
    parser.add_argument("--depth-encoding", choices=("16UC1", "32FC1"), default="16UC1",
                        help="registered depth as the openni driver sends it (16UC1 mm, default) or 32FC1 m")
    parser.add_argument("--camera-hz", type=float, default=None,
                        help="Kinect frames per simulated second; must divide the control rate (default: every "
                             "control tick, 10 Hz; the real Kinect streams 30)")
    parser.add_argument("--real-time-factor", type=float, default=1.0,
                        help="simulated seconds per wall second in real-time mode (default 1)")
    parser.add_argument("--out", type=Path, default=Path("out/serve"), help="output directory (results.jsonl)")
    parser.set_defaults(func=run)


def episode_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The config changes the options ask for (``None``: not given)."""
    from twin.episode.config import perception_settings

    if args.world is not None and args.world_seed is not None:
        raise ConfigError("--world serves a world file: give it or --world-seed, not both")
    if args.steps is not None and args.steps < 1:
        raise ConfigError("--steps must be at least 1")
    changes: dict[str, Any] = {} if args.config is not None else dict(perception_settings("ssd"))
    default_house = args.world_seed is None and args.config is None and args.world is None
    changes.update({"world.seed": DEFAULT_HOUSE_SEED if default_house else args.world_seed,
                    "task.seed": args.seed, "task.max_decision_steps": args.steps})
    if args.assets is not None:
        changes["world.assets"] = args.assets
    if args.targets is not None:
        if len(args.targets) == 1 and args.targets[0].isdigit():
            changes["task.n_targets"] = int(args.targets[0])
        else:
            changes["task.targets"] = tuple(args.targets)
    return changes


def served_config(args: argparse.Namespace) -> EpisodeConfig:
    from twin.commands.world_files import world_files
    from twin.config_files import episode_config, override

    config = episode_config(args.config, episode_changes(args))
    if args.world is not None:  # instead of the config's world, whatever it was
        world_file = str(world_files(args.world)[0])
        config = override(config, {"world.file": world_file, "world.preset": None, "world.digest": None})
    return config


def topic_server(args: argparse.Namespace, topics: RosTopics) -> RosbridgeServer | Ros2Server:
    """The transport the command line asks for, not yet started."""
    if args.transport == "ros2":
        from twin.ros.ros2_server import Ros2Server

        return Ros2Server(claimed_topic=topics.odometry, lockstep=args.lockstep)
    from twin.ros.rosbridge_server import RosbridgeServer

    return RosbridgeServer(args.host, args.port)


def run(args: argparse.Namespace) -> int:
    from finder.ros.topics import RosTopics
    from twin.ros.served_twin import ServeConfig, ServedTwin

    config = served_config(args)
    topics = RosTopics.ros2_defaults() if args.transport == "ros2" else RosTopics()
    serve = ServeConfig(lockstep=args.lockstep, camera_hz=args.camera_hz, depth_encoding=args.depth_encoding,
                        real_time_factor=args.real_time_factor, topics=topics)
    logging.basicConfig(level=logging.WARNING, format="finder serve: %(message)s")
    logging.getLogger("twin.ros").setLevel(logging.INFO)
    with topic_server(args, topics) as server:
        twin = ServedTwin(config, server, serve, args.out)
        print(banner(twin, server, args.host, args.config), flush=True)
        in_main = threading.current_thread() is threading.main_thread()  # signals can be set there only
        previous = signal.signal(signal.SIGINT, _stop_once(twin)) if in_main else None
        try:
            row = twin.run()
        finally:
            if in_main:
                signal.signal(signal.SIGINT, previous)
    print(f"{row.episode_id}: found {len(row.found)}/{row.num_targets} ({', '.join(row.found) or 'none'}), "
          f"false claims {len(row.false_claims)}, success {row.success}, path {row.path_length_m:.1f} m, "
          f"{row.sim_time_s:.1f} s simulated in {row.wall_time_s:.1f} s; stop: {row.stop_reason}"
          + (f"; {row.error}" if row.error else "") + f"; wrote {args.out / 'results.jsonl'}")
    return 0


def banner(twin: ServedTwin, server: RosbridgeServer | Ros2Server, host: str, config_file: Path | None = None) -> str:
    """What the command prints on start: where, what to find, and the client's command line."""
    from twin.episode.run import agent_map_bounds
    from twin.ros.rosbridge_server import RosbridgeServer

    scene, config, serve = twin.scene, twin.config, twin.serve
    if isinstance(server, RosbridgeServer):
        shown_host = socket.gethostname() if host in ("0.0.0.0", "::", "") else host
        url, where = f"ws://{shown_host}:{server.port}", "rosbridge v2"
    else:
        url, where = "ros2", f"a ROS 2 node, ROS_DOMAIN_ID {server.domain_id}"
    bounds = " ".join(repr(v) for v in agent_map_bounds(scene.world))  # exact: the in-process episode's map
    mode = "lockstep: one control period per velocity message" if serve.lockstep else "real time"
    client = (f"finder run --robot {url} --targets {' '.join(scene.targets)} --map-bounds {bounds} "
              f"--world-seed {config.world.seed} --seed {config.task.seed} --steps {config.task.max_decision_steps}"
              + ("" if config_file is None else f" --config {config_file}")
              + (" --lockstep" if serve.lockstep else ""))
    return "\n".join([
        f"serving the twin's TurtleBot2 at {url} ({where}, {mode})",
        f"episode {config.episode_id}: find {', '.join(scene.targets)}; map bounds {bounds} m (the house + 1 m); "
        f"budget {config.budget_s:.0f} s of simulated time",
        "run the method with:",
        f"  {client}",
    ])


def _stop_once(twin: ServedTwin) -> Callable[[int, FrameType | None], None]:
    """A SIGINT handler: the first Ctrl-C ends the episode (the row so far is written), the next one quits."""

    def handler(signum: int, frame: FrameType | None) -> None:
        print("finder serve: stopping (Ctrl-C again to quit at once)", flush=True)
        twin.stop()
        signal.signal(signal.SIGINT, signal.default_int_handler)

    return handler
