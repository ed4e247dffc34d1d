"""The VLFM-style baseline's settings: VLFM's published code wherever the offline models allow (its
profile in :mod:`finder.method_config` sets them).

What follows VLFM's code (``vlfm/mapping/value_map.py``, ``vlfm/policy/itm_policy.py``):
- the value map's update is the confidence-weighted average of the raw score,
  V = (C_old V_old + C S) / (C_old + C), with C = (C_old^2 + C^2) / (C_old + C);
- the cone confidence cos^2(theta / (FOV/2) * pi/2) is rescaled to [0.25, 1], and a new observation
  below 0.35 that is also below the stored confidence is ignored;
- a frontier's value is the median of the value map within 0.5 m of its midpoint;
- the prompt is "Seems like there is a {x} ahead.";
- the robot stops for a target within 0.9 m of it;
- one target at a time, the value map reset when the target changes (VLFM is single-object).

What differs, because the offline models do not allow it: VLFM scores the RGB image against the
prompt with BLIP-2's image-text matching head; here the score is the MiniLM cosine between that
prompt and a caption of the frame's detections (:class:`finder.perception.scene_scorer.CaptionSceneScorer`),
an object-level score. The frontier read-out runs on the method's unified map, which for one
target is VLFM's value map under an affine rescaling (the min-max of Eq. 6, redone at every
decision): within one decision the median and the ranking of frontiers are VLFM's. Keeping a
frontier is this project's selector for every method (a 0.05 margin in rescaled units, a 1 m
match, 5 selections of commitment, a blacklist of failed points), not VLFM's (it keeps its last
frontier unless that one's value drops by 0.01, matched within 0.5 m). VLFM's obstacle map, its
PointNav policy and its stair handling are replaced by this project's occupancy map and A* +
dynamic-window navigation, as for every method. The profile sets its parts whatever a config
file says for them.
"""

from __future__ import annotations

VLFM_PROMPT = "Seems like there is a {x} ahead."
VLFM_MIN_CONFIDENCE = 0.25
VLFM_DECISION_THRESHOLD = 0.35
VLFM_FRONTIER_RADIUS_M = 0.5
VLFM_STOP_DISTANCE_M = 0.9
VLFM_KEEP_MARGIN = 0.01  # the last frontier is kept while its value + 0.01 exceeds its last value
VLFM_MATCH_RADIUS_M = 0.5  # a frontier this close to the last one is the last one
