"""The L3MVN-style baseline: L3MVN's zero-shot code where the offline models and the twin allow.

What follows L3MVN's zero-shot policy (``main_llm_zeroshot.py``, ``agents/sem_exp.py`` and
``envs/utils/fmm_planner.py`` of its published code):
- candidates are frontiers of more than 4 cells between 0.5 and 5 m from the robot, ranked by size
  plus 8 when nearer than 3 m, at most the 4 best (5 cm cells, as there); equal ranks keep the
  order of the components' labels, which scan the map row by row (here: each frontier's first cell
  in row-major order), never a map's semantic value;
- a candidate's context is the categories of the semantic map within a 4 x 4 m square (+-2 m)
  around it;
- with a context, its score is the target's share of a softmax over the benchmark's goal
  categories (L3MVN: the six HM3D ones) of how well each fits "a room containing <context>";
  without one, its rank score / the best rank score * 0.1 + 0.1;
- the choice: the best-scoring candidate if its score exceeds 0.3, else the first candidate in rank
  order scoring above 0.1, else the first candidate;
- the first goal, and the goal of a decision without candidates, is a random point of the 24 x 24 m
  local map centred on the robot, each coordinate at sigmoid(6 z) of its side (:class:`L3mvnSelector`),
  clipped into the twin's map (its planner cannot plan beyond it; L3MVN's 48 m map holds the point);
- a goal is kept for L3MVN's 25 steps: Habitat's step is an action (0.25 m forward or a 30 deg turn),
  the twin decides at 2.5 Hz, so the period is converted by distance, 25 forward steps (6.25 m) at the
  robot's top speed (0.3 m/s: 0.12 m a decision): 53 decisions (:func:`redecision_selections`);
- it stops for a target within 0.75 m of it: its planner stops 0.25 m from the target's cells
  dilated by 0.5 m (10 cells).

L3MVN's own bug, and the choice made: its loop over the labelled frontier components starts at the
second (``for i in range(1, len(props))``), so the first component, in label order, is never a
candidate. Not reproduced: every frontier that passes the size and distance tests is a candidate
(reproducing it would drop the component nearest the map's first row, an artefact of the map's
orientation that the twin's map does not share).

What differs, and why:
- the 360 deg turn in place at the start is kept (L3MVN has none): the Kinect sees nothing nearer
  than 0.8 m and the controller does not drive into unseen space, so without the turn a robot whose
  surroundings are unseen turns on the spot towards its first goal; the random first goal follows the turn;
  across unseen space the navigator may still spend tens of decisions turning towards it;
- the fit: L3MVN scores the sentence "A room containing A, B, and {x}." for every category x with
  GPT-2-large (minus the mean token loss); no causal language model ships offline, so a category's
  fit is the MiniLM cosine between the category and "A room containing A and B.", divided by a
  temperature of 0.1 (chosen before any episode ran, so that a cosine lead of 0.1 counts one nat, of
  the order of the spread of GPT-2's mean-token scores; not tuned);
- a target outside the goal categories (in the scale suite, 7 of its 13 targets) gets the size-only
  score everywhere: L3MVN cannot be asked for it at all;
- distances are Euclidean from the robot (L3MVN: fast-marching path lengths), and a candidate's
  point is the frontier's member nearest its centroid (L3MVN: the centroid cell, off the frontier);
- a goal that fails to plan, or a frontier reached while still a frontier, is banned for a while (the
  selector's blacklist) and a new goal taken at the next decision, and a frontier that vanishes is
  replaced before the period ends (L3MVN keeps heading to its point until the period ends, and stops
  the episode after 26 failed replans): in the twin an unreachable point would otherwise hold the
  robot for the whole period;
- a category counts as context with semantic evidence of at least 0.25 (L3MVN: any); the frontier
  extraction drops groups under 6 cells before this rule sees them, so ``min_cells`` (L3MVN's
  "area > 4") does not bind at the default map settings; L3MVN's look-down camera moves and its
  semantic map are replaced by the twin's fixed Kinect and the project's maps and navigation;
- the maps keep an OtO channel (the fusion needs one channel), which does not enter the choice.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from finder.agent.frontier_selection import FrontierChoice, FrontierScorer, FrontierSelector, FrontierSelectorConfig
from finder.errors import ConfigError
from finder.mapping.frontiers import Frontier
from finder.mapping.grid import GridSpec
from finder.mapping.maps import FinderMaps
from finder.perception.embedding import TextEmbedder
from finder.types import Pose2D
from finder.vocabulary import HM3D_TARGETS

L3MVN_STOP_DISTANCE_M = 0.75  # 0.25 m (its planner's stop) to a goal dilated by 0.5 m (10 cells)
L3MVN_GOAL_PERIOD_STEPS = 25  # its global goal is re-decided every 25 local steps
HABITAT_FORWARD_STEP_M = 0.25
L3MVN_LOCAL_MAP_M = 24.0  # 480 cells of 5 cm: the square its random goals are drawn in


@dataclass(frozen=True)
class L3mvnConfig:
    min_cells: int = 5  # "area > 4"
    min_distance_m: float = 0.5
    max_distance_m: float = 5.0
    near_m: float = 3.0  # nearer candidates get the size bonus
    near_bonus_cells: float = 8.0
    max_candidates: int = 4
    context_half_width_m: float = 2.0
    min_evidence: float = 0.25  # semantic-map evidence that counts as "a category is there"
    categories: tuple[str, ...] = HM3D_TARGETS  # the softmax's goal categories
    temperature: float = 0.1
    accept_share: float = 0.3
    fallback_share: float = 0.1

    def __post_init__(self) -> None:
        if self.min_cells < 1 or self.max_candidates < 1 or not self.categories:
            raise ConfigError("L3mvnConfig needs min_cells >= 1, max_candidates >= 1 and some categories")
        if not 0.0 <= self.min_distance_m < self.max_distance_m or self.temperature <= 0.0:
            raise ConfigError("L3mvnConfig needs 0 <= min_distance_m < max_distance_m and temperature > 0")


def room_prompt(context: Sequence[str]) -> str:
    """The room description a category is compared with: "A room containing A, B and C."."""
    names = list(context)
    listed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    return f"A room containing {listed}."


class L3mvnScorer:
    """A set scorer: the choice rule of the module docstring as scores the selector's maximum follows.

    The chosen candidate scores 2, the other candidates 1 minus a hundredth per rank, frontiers
    that are not candidates -1 minus a thousandth per metre; a best score below 0 (no candidate)
    makes :class:`L3mvnSelector` draw a random goal instead.
    """

    def __init__(self, maps: FinderMaps, embedder: TextEmbedder, config: L3mvnConfig | None = None) -> None:
        self.maps = maps
        self.embedder = embedder
        self.config = config or L3mvnConfig()
        self._fits: dict[tuple[str, ...], np.ndarray] = {}  # context -> the categories' shares

    @property
    def name(self) -> str:
        return "l3mvn"

    def score(self, frontier: Frontier, robot: Pose2D) -> float:
        return self.score_all([frontier], robot)[0]

    def score_all(self, frontiers: Sequence[Frontier], robot: Pose2D) -> list[float]:
        cfg = self.config
        scores = [-1.0 - 1e-3 * _dist(f, robot) for f in frontiers]
        ranked = sorted(
            (i for i, f in enumerate(frontiers)
             if f.size_cells >= cfg.min_cells and cfg.min_distance_m < _dist(f, robot) < cfg.max_distance_m),
            key=lambda i: (-self._rank_score(frontiers[i], robot), *_first_cell(frontiers[i])),
        )[: cfg.max_candidates]
        if not ranked:
            return scores
        best_rank = max(self._rank_score(frontiers[i], robot) for i in ranked)
        shares = [self.target_share(frontiers[i], self._rank_score(frontiers[i], robot) / best_rank) for i in ranked]
        chosen = self.choose(shares)
        for rank, i in enumerate(ranked):
            scores[i] = 2.0 if rank == chosen else 1.0 - 0.01 * rank
        return scores

    def choose(self, shares: Sequence[float]) -> int:
        """L3MVN's rule over the candidates' shares, in rank order (see the module docstring)."""
        cfg = self.config
        best = max(shares)
        if best > cfg.accept_share:
            return shares.index(best)
        if best > cfg.fallback_share:
            return next(k for k, s in enumerate(shares) if s > cfg.fallback_share)
        return 0

    def target_share(self, frontier: Frontier, relative_rank_score: float) -> float:
        context = self.context(frontier.x_m, frontier.y_m)
        targets = self.maps.targets
        if not context or not targets or targets[0] not in self.config.categories:
            return relative_rank_score * 0.1 + 0.1
        return float(self.shares(context)[self.config.categories.index(targets[0])])

    def shares(self, context: Sequence[str]) -> np.ndarray:
        """Softmax over the goal categories of cosine(category, room prompt) / temperature."""
        key = tuple(context)
        if key not in self._fits:
            vectors = self.embedder.embed([*self.config.categories, room_prompt(context)])
            logits = (vectors[:-1] @ vectors[-1]) / self.config.temperature
            weights = np.exp(logits - logits.max())
            self._fits[key] = weights / weights.sum()
        return self._fits[key]

    def context(self, x_m: float, y_m: float) -> list[str]:
        """Semantic-map categories with evidence in the square of half-width ``context_half_width_m``."""
        sem = self.maps.semantic
        if not sem.labels:
            return []
        spec = self.maps.spec
        r = math.ceil(spec.meters_to_cells(self.config.context_half_width_m))
        row, col = (int(v) for v in spec.world_to_cell(x_m, y_m))
        r0, r1 = max(0, row - r), min(spec.height_cells, row + r + 1)
        c0, c1 = max(0, col - r), min(spec.width_cells, col + r + 1)
        if r0 >= r1 or c0 >= c1:
            return []
        present = sem.evidence[:, r0:r1, c0:c1].reshape(len(sem.labels), -1).max(axis=1) >= self.config.min_evidence
        return [lab for lab, p in zip(sem.labels, present, strict=True) if p]

    def _rank_score(self, frontier: Frontier, robot: Pose2D) -> float:
        bonus = self.config.near_bonus_cells if _dist(frontier, robot) < self.config.near_m else 0.0
        return frontier.size_cells + bonus


class L3mvnSelector(FrontierSelector):
    """The frontier selector with L3MVN's random goals: the first goal of an episode, and the goal of a
    decision without candidates (every score below 0), is a random point of the 24 x 24 m square
    centred on the robot, each coordinate at sigmoid(6 z) of its side, z standard normal (L3MVN's
    draw over its local map, which favours the square's edges). A random goal is kept for
    ``period`` selections or until it fails; the candidates' choice is kept as long by the
    selector's commitment, which the profile sets to the same period.
    """

    def __init__(
        self, scorer: FrontierScorer, config: FrontierSelectorConfig, rng: np.random.Generator, period: int,
        spec: GridSpec | None = None,
    ) -> None:
        super().__init__(scorer, config)
        self.rng = rng
        self.spec = spec  # the map a random goal is clipped into (the planner cannot reach beyond it)
        self.period = period
        self._random: Frontier | None = None
        self._random_left = 0
        self._started = False

    def select(self, frontiers: Sequence[Frontier], robot: Pose2D) -> FrontierChoice | None:
        opening = not self._started
        self._started = True
        if self._random is not None and self._random_left > 0:
            self._random_left -= 1
            self._clock += 1
            return FrontierChoice(self._random, 0.0, kept=True)
        choice = None if opening else super().select(frontiers, robot)
        if choice is not None and choice.score >= 0.0:
            self._random = None
            return choice
        self.reset_current()
        self._random = self._draw(robot)
        self._random_left = self.period - 1
        return FrontierChoice(self._random, 0.0, kept=False)

    def blacklist_point(self, xy: tuple[float, float]) -> None:
        if self._random is not None and math.dist(xy, (self._random.x_m, self._random.y_m)) < 1e-9:
            self._random, self._random_left = None, 0  # reached or failed: the next decision draws anew
            return
        super().blacklist_point(xy)

    def _draw(self, robot: Pose2D) -> Frontier:
        share = 1.0 / (1.0 + np.exp(-6.0 * self.rng.standard_normal(2)))
        x, y = (robot.x_m + (s - 0.5) * L3MVN_LOCAL_MAP_M for s in (float(share[0]), float(share[1])))
        if self.spec is not None:
            (x0, y0), (x1, y1) = self.spec.cell_to_world(0, 0), self.spec.cell_to_world(
                self.spec.height_cells - 1, self.spec.width_cells - 1)
            x, y = min(max(x, float(x0)), float(x1)), min(max(y, float(y0)), float(y1))
        return Frontier(x, y, np.zeros((0, 2), dtype=np.int64), 0.0, math.hypot(x - robot.x_m, y - robot.y_m))


def redecision_selections(max_linear_mps: float, decision_hz: float) -> int:
    """L3MVN's 25-step goal period as decisions: the distance 25 forward steps of 0.25 m cover, at the
    robot's top speed (6.25 m at 0.3 m/s is 20.8 s, 53 decisions at 2.5 Hz)."""
    return math.ceil(L3MVN_GOAL_PERIOD_STEPS * HABITAT_FORWARD_STEP_M * decision_hz / max_linear_mps - 1e-9)


def _first_cell(frontier: Frontier) -> tuple[int, int]:
    """The frontier's first cell in row-major order (its cells are listed so): L3MVN's tie-break is its
    components' label order, which scans the map row by row."""
    return int(frontier.cells_rc[0, 0]), int(frontier.cells_rc[0, 1])


def _dist(frontier: Frontier, robot: Pose2D) -> float:
    return math.hypot(frontier.x_m - robot.x_m, frontier.y_m - robot.y_m)
