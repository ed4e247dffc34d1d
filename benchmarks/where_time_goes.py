"""Where a method's simulated time goes: each decision step of its episodes classified by what the robot did.

Run: .venv/bin/python benchmarks/where_time_goes.py [--method finder] [--episodes 10] [--steps 1000]

Episodes are the first N of the ``val`` split of the shipped dataset (houses-v1-semantic), at the
benchmark tables' settings (160x120 Kinect, perfect detector). A decision step (0.4 s at the agent's
default 2.5 Hz) counts as
- ``look-around``: the agent's spin in place (at the start); ``backing off``: a bumper recovery;
- ``driving``: the base moved >= 4 cm (0.1 m/s at 2.5 Hz), ``turning``: it turned >= 0.1 rad and moved
  less, ``still``: neither;
per phase (to a frontier or to a target). A still step is broken down by what its control ticks
were doing most often (the navigator's ticks are watched, not changed): ``no path`` (waiting to plan
or replan), ``recovery <mode>``, ``controller braking`` (every rollout collides), ``held by unseen``
(the controller stops short of unseen space on its way), ``stop command`` (the controller commanded
nothing), ``creeping command`` (it commanded less than 4 cm and 0.1 rad per decision step: 0.1 m/s and
0.25 rad/s at 2.5 Hz), ``commanded motion``
(it asked for more than the base then did), ``no goal`` (``unwatched``: a method without the planned
navigator). Printed: the share of time per class, the mean speed while driving, the number of goal
changes per episode, and the path length against l.
"""

from __future__ import annotations

import argparse
import math
from collections import Counter
from typing import Any

from threadpoolctl import threadpool_limits

from twin.config_files import override
from twin.episode.config import EpisodeConfig
from twin.episode.run import run_episode_traced
from twin.trials.dataset import load_dataset

MOVED_M = 0.04
TURNED_RAD = 0.1
STOPPED = 1e-3  # m/s and rad/s below which a command is a stop


def watch_ticks(navigator: Any, ticks: Counter[str], decision_s: float) -> None:
    """Wrap a :class:`finder.planning.navigator.Navigator`'s ``step`` (and its controller) so that every
    control tick adds what it was doing to ``ticks``. A command slower than a "driving" or "turning"
    decision step of ``decision_s`` seconds is creeping."""
    creep_mps, creep_radps = MOVED_M / decision_s, TURNED_RAD / decision_s
    step, compute = navigator.step, navigator.controller.compute
    last: dict[str, Any] = {"dwa": None}

    def compute_watched(*args: Any, **kwargs: Any) -> Any:
        last["dwa"] = out = compute(*args, **kwargs)
        return out

    def step_watched(*args: Any, **kwargs: Any) -> Any:
        last["dwa"] = None
        status = step(*args, **kwargs)
        dwa, command = last["dwa"], status.command
        moving = abs(command.linear_mps) > STOPPED or abs(command.angular_radps) > STOPPED
        if status.state.value == "idle":
            ticks["no goal"] += 1
        elif status.recovery.value != "none":
            ticks[f"recovery {status.recovery.value}"] += 1
        elif dwa is None:
            ticks["no path" if not moving else "commanded motion"] += 1
        elif not dwa.admissible:
            ticks["controller braking"] += 1
        elif dwa.held_by_unseen_xy_m is not None and not moving:
            ticks["held by unseen"] += 1
        elif not moving:
            ticks["stop command"] += 1
        elif abs(command.linear_mps) < creep_mps and abs(command.angular_radps) < creep_radps:
            ticks["creeping command"] += 1
        else:
            ticks["commanded motion"] += 1
        return status

    navigator.controller.compute = compute_watched
    navigator.step = step_watched


def classify(episode: EpisodeConfig) -> tuple[Counter[str], dict[str, float], Any]:
    steps: Counter[str] = Counter()
    stats = {"driving_m": 0.0, "goal_changes": 0.0}
    last: dict[str, Any] = {"pose": None, "goal": None}
    ticks: Counter[str] = Counter()  # this decision step's control ticks, by what the navigator did

    def observe(agent: Any, frame: Any) -> None:
        inner = getattr(getattr(agent, "navigator", None), "navigator", None)
        if inner is not None and not last.get("watched"):
            watch_ticks(inner, ticks, 1.0 / episode.method.agent.decision_hz)
            last["watched"] = True
        pose = agent.robot.odometry().pose
        phase = getattr(agent, "phase", None)
        name = getattr(phase, "value", "policy")
        prev = last["pose"]
        last["pose"] = pose
        if prev is None:
            return
        moved = math.hypot(pose.x_m - prev.x_m, pose.y_m - prev.y_m)
        turned = abs(math.remainder(pose.yaw_rad - prev.yaw_rad, 2 * math.pi))
        driver = getattr(agent, "driver", None)
        if name == "look_around":
            steps["look-around"] += 1
        elif driver is not None and driver.backing_off:
            steps["backing off (bumper)"] += 1
        elif moved >= MOVED_M:
            steps[f"driving ({name})"] += 1
            stats["driving_m"] += moved
        elif turned >= TURNED_RAD:
            steps[f"turning ({name})"] += 1
        else:
            steps[f"still ({name})"] += 1
            cause = ticks.most_common(1)[0][0] if ticks else ("no goal" if last.get("watched") else "unwatched")
            steps[f"  still: {cause}"] += 1
        ticks.clear()
        goal = getattr(agent, "goal", None)
        if goal is not None and goal != last["goal"] and (last["goal"] is None or goal.xy_m != last["goal"].xy_m):
            stats["goal_changes"] += 1.0
        last["goal"] = goal

    row, _trace = run_episode_traced(episode, observer=observe)
    return steps, stats, row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--method", default="finder")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--steps", type=int, default=1000)
    args = parser.parse_args()
    base = override(EpisodeConfig(), {"method.name": args.method, "task.max_decision_steps": args.steps,
                                      "robot.turtlebot.kinect.width_px": 160,
                                      "robot.turtlebot.kinect.height_px": 120})
    period_s = 1.0 / base.method.agent.decision_hz
    total: Counter[str] = Counter()
    sums = {"driving_m": 0.0, "goal_changes": 0.0}
    paths, optimal, successes = 0.0, 0.0, 0
    with threadpool_limits(limits=1):
        for config in load_dataset("houses-v1-semantic").configs("val", base, args.episodes):
            steps, stats, row = classify(config)
            total.update(steps)
            sums = {k: v + stats[k] for k, v in sums.items()}
            successes += int(row.success)
            if row.success:
                paths += row.path_length_m
                optimal += row.optimal_length_m
            print(f"{row.episode_id}: success {row.success} found {len(row.found)}/{row.num_targets} "
                  f"steps {row.decision_steps} path {row.path_length_m:.1f} m (l {row.optimal_length_m:.1f} m)")
    n_steps = sum(c for k, c in total.items() if not k.startswith("  "))
    print(f"\n{args.method}, {args.episodes} val episodes, {n_steps} decision steps "
          f"({n_steps * period_s:.0f} s simulated)")
    for name, count in total.most_common():
        if not name.startswith("  "):
            print(f"  {name:28s} {100 * count / n_steps:5.1f}%")
    print("  still steps, by what their control ticks did most:")
    for name, count in total.most_common():
        if name.startswith("  "):
            print(f"    {name[len('  still: '):]:26s} {100 * count / n_steps:5.1f}%")
    driving = sum(c for k, c in total.items() if k.startswith("driving"))
    if driving:
        print(f"  mean speed while driving: {sums['driving_m'] / (driving * period_s):.2f} m/s")
    print(f"  goal changes per episode: {sums['goal_changes'] / args.episodes:.1f}")
    if successes:
        print(f"  successes {successes}: path / l = {paths / optimal:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
