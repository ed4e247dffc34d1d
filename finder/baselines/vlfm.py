"""The VLFM-style baseline's settings: VLFM's published code wherever the offline models and the twin
allow (its profile in :mod:`finder.method_config` sets them, whatever a config file says for them).

What follows VLFM's code (``vlfm/mapping/value_map.py``, ``vlfm/utils/img_utils.py``,
``vlfm/policy/itm_policy.py``, ``vlfm/policy/base_objectnav_policy.py``):
- the cone: every cell of the FOV sector nearer along the optical axis than its image column's
  farthest depth, obstacles and what stands behind a low object included; no-return pixels beyond
  the range count as the range; the sector's edge is lit (:mod:`finder.mapping.value_cone`);
- the cone confidence cos^2(theta / (FOV/2) * pi/2), rescaled to [0.25, 1]; a new observation below
  0.35 that is also below the stored confidence is ignored;
- the update is the confidence-weighted average of the raw score, V = (C_old V_old + C S) / (C_old + C),
  with C = (C_old^2 + C^2) / (C_old + C); the value map is not masked by the explored area
  (``sync_explored_areas`` is off in VLFM's configuration);
- a frontier's value is the median of the value map's cells above 0 within 0.5 m of its point, -1
  when there are none, read on the value map itself (no rescaling; ``FrontierConfig.value_map``);
- the choice: the last frontier (the same point, or the nearest within 0.5 m) is kept while its value
  + 0.01 exceeds its value when last chosen or kept, else the best frontier is taken; no margin
  against the best, no commitment, no distance term (``keep_rule="last_value"``);
- the prompt is "Seems like there is a {x} ahead."; the robot stops for a target within 0.9 m of it;
- one target at a time, the value map reset when the target changes (VLFM is single-object).

VLFM's own bug, and the choice made: its cycle check (``AcyclicEnforcer``) keeps a set of fresh
``StateAction`` objects that define a hash but no equality, so membership never holds and the
check never fires; VLFM therefore always takes the best frontier when it drops the last one. The
project has no cycle check, which behaves the same (reproduced).

What differs, and why:
- the score: VLFM scores the RGB image against the prompt with BLIP-2's image-text matching head;
  no image-text model ships offline, so the score is the MiniLM cosine between the prompt and a
  caption of the frame's detections (:class:`finder.perception.scene_scorer.CaptionSceneScorer`),
  an object-level score;
- a frontier that fails to plan or is reached while still a frontier is banned for a while (the
  selector's blacklist, as for every method): VLFM has none, but its learned PointNav policy keeps
  driving at any point, and in the twin a point the planner cannot reach, or one that stays a
  frontier once reached (a gap the camera cannot see through), would be chosen again at every
  decision until the episode's budget ran out; the agent's give-up after 75 decisions on one goal
  is kept for the same reason;
- the cone's columns are equal bearing bins (120 over the FOV) and a cell is judged by its centre's
  bin: VLFM draws a polygon through its image columns' points; the cone is centred on the camera's
  position, VLFM's on its map pixel;
- the frontier disc is the cells within 10 cells of the point by their centres; VLFM's is OpenCV's
  filled circle of radius 10, drawn about the crop's corner near a map edge;
- frontiers are this project's (free cells next to unknown, groups of at least 6 cells, the member
  nearest the centroid as the point), on its occupancy map; VLFM's come from its obstacle map's
  explored area and its frontier package's midpoints;
- VLFM's obstacle map, its PointNav policy and its stair handling are replaced by this project's
  occupancy map and A* + dynamic-window navigation, as for every method; the initial 360 deg turn is
  VLFM's and every frontier method's here; a target is approached and declared with the common
  rule (a confirmed track within the stop distance), VLFM's object map and its detector thresholds
  are replaced by the project's tracker.
"""

from __future__ import annotations

VLFM_PROMPT = "Seems like there is a {x} ahead."
VLFM_MIN_CONFIDENCE = 0.25
VLFM_DECISION_THRESHOLD = 0.35
VLFM_FRONTIER_RADIUS_M = 0.5
VLFM_STOP_DISTANCE_M = 0.9
VLFM_KEEP_MARGIN = 0.01  # the last frontier is kept while its value + 0.01 exceeds its last value
VLFM_MATCH_RADIUS_M = 0.5  # a frontier this close to the last one is the last one
