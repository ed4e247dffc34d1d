"""A detector judged against the ground-truth segmentation of the frames it saw.

For one frame: every object instance with visible pixels becomes a :class:`VisibleInstance` (its
category, the box of its visible mask, its share of the image and the median valid depth of its
mask). Detections are matched to instances greedily, best score first: a detection takes the
unmatched instance of its own label with the highest box IoU, if that IoU is at least
``iou_threshold`` (a true positive); otherwise, if it overlaps an unmatched instance of another
category at that IoU, it is a *confusion* (it counts against precision and is recorded as
"instance seen as label"); otherwise it is a false positive on background. Labels are matched
strictly: a COCO "chair" on an armchair is a confusion, since a search for a chair that stops at
an armchair is a false claim.

Tallies follow the usual convention: recall per category over the instances "in view" (at least
``min_area_fraction`` of the image, 2% by default), precision over every detection at or above
the score threshold, whatever the size of what it matched.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from finder.perception.detector import BoxXyxy, box_iou, mask_box
from finder.types import Detection

# The large COCO categories the detection benchmark's target counts: the household objects a COCO
# detector has a class for and a house holds.
LARGE_COCO_CATEGORIES: tuple[str, ...] = (
    "bed", "sofa", "chair", "toilet", "tv", "refrigerator", "oven", "sink", "dining table", "plant", "laptop",
)


@dataclass(frozen=True)
class VisibleInstance:
    instance_id: str
    category: str
    box_xyxy_px: BoxXyxy
    area_fraction: float  # visible pixels / image pixels
    distance_m: float  # median valid depth of the visible pixels; NaN when none is valid


@dataclass(frozen=True)
class ScoredBox:
    """A detection as the judge sees it (no mask)."""

    label: str
    score: float
    box_xyxy_px: BoxXyxy


@dataclass(frozen=True)
class MatchedDetection:
    detection: ScoredBox
    instance_id: str | None  # the instance it matched (its own label or a confusion), None on background
    true_category: str | None
    iou: float

    @property
    def correct(self) -> bool:
        return self.true_category == self.detection.label


@dataclass(frozen=True)
class FrameJudgement:
    instances: tuple[VisibleInstance, ...]
    detections: tuple[MatchedDetection, ...]

    def detected_as(self, instance_id: str) -> tuple[str, float] | None:
        """(label, score) of the detection that matched an instance, None if none did."""
        for m in self.detections:
            if m.instance_id == instance_id:
                return m.detection.label, m.detection.score
        return None


def visible_instances(
    masks: Mapping[str, tuple[str, NDArray[np.bool_]]], depth_m: NDArray[np.float32]
) -> tuple[VisibleInstance, ...]:
    """The instances of a frame from their visible masks (``twin.sim.segmentation.instance_masks``)."""
    total = depth_m.size
    out = []
    for instance_id, (category, mask) in masks.items():
        box = mask_box(mask)
        if box is None:
            continue
        depths = depth_m[mask]
        valid = depths[depths > 0.0]
        distance = float(np.median(valid)) if valid.size else float("nan")
        out.append(VisibleInstance(str(instance_id), category, box, float(np.count_nonzero(mask)) / total, distance))
    return tuple(out)


def scored_boxes(detections: Sequence[Detection]) -> tuple[ScoredBox, ...]:
    return tuple(ScoredBox(d.label, float(d.score), d.box_xyxy_px) for d in detections)


def judge_frame(
    instances: Sequence[VisibleInstance], detections: Sequence[ScoredBox], iou_threshold: float = 0.5
) -> FrameJudgement:
    """Match detections to instances (see the module docstring)."""
    order = sorted(range(len(detections)), key=lambda i: (-detections[i].score, i))
    boxes = np.array([inst.box_xyxy_px for inst in instances], dtype=np.float64).reshape(-1, 4)
    taken = np.zeros(len(instances), dtype=bool)
    matched: list[MatchedDetection] = []
    for i in order:
        det = detections[i]
        ious = box_iou(np.array([det.box_xyxy_px], dtype=np.float64), boxes)[0] if len(instances) else np.zeros(0)
        ok = (ious >= iou_threshold) & ~taken
        same = ok & np.array([inst.category == det.label for inst in instances], dtype=bool)
        pick = same if same.any() else ok
        if pick.any():
            j = int(np.argmax(np.where(pick, ious, -1.0)))
            taken[j] = True
            matched.append(MatchedDetection(det, instances[j].instance_id, instances[j].category, float(ious[j])))
        else:
            best = float(ious.max()) if ious.size else 0.0
            matched.append(MatchedDetection(det, None, None, best))
    return FrameJudgement(tuple(instances), tuple(matched))


@dataclass
class CategoryTally:
    in_view: int = 0
    detected: int = 0
    false_positives: int = 0  # detections with this label that matched nothing of it

    @property
    def recall(self) -> float:
        return self.detected / self.in_view if self.in_view else float("nan")


@dataclass
class DetectionTally:
    """Totals over many judged frames at one score threshold."""

    min_area_fraction: float = 0.02
    score_threshold: float = 0.5
    categories: dict[str, CategoryTally] = field(default_factory=dict)
    confusions: dict[tuple[str, str], int] = field(default_factory=dict)  # (true category, detected label) -> n
    true_positives: int = 0
    false_positives: int = 0

    def add(self, frame: FrameJudgement) -> None:
        kept = [m for m in frame.detections if m.detection.score >= self.score_threshold]
        hit = {m.instance_id for m in kept if m.correct}
        for inst in frame.instances:
            if inst.area_fraction >= self.min_area_fraction:
                tally = self.categories.setdefault(inst.category, CategoryTally())
                tally.in_view += 1
                tally.detected += int(inst.instance_id in hit)
        for m in kept:
            if m.correct:
                self.true_positives += 1
                continue
            self.false_positives += 1
            self.categories.setdefault(m.detection.label, CategoryTally()).false_positives += 1
            if m.true_category is not None:
                key = (m.true_category, m.detection.label)
                self.confusions[key] = self.confusions.get(key, 0) + 1

    @property
    def precision(self) -> float:
        n = self.true_positives + self.false_positives
        return self.true_positives / n if n else float("nan")

    def recall_over(self, categories: Sequence[str]) -> tuple[int, int]:
        """(detected, in view) summed over ``categories``."""
        tallies = [self.categories[c] for c in categories if c in self.categories]
        return sum(t.detected for t in tallies), sum(t.in_view for t in tallies)
