"""The results row: one (episode, method) pair, as an episode returns it and the results file stores it.

One type serves the episode runner, the batch runner, the results file, the statistics and the
reports. ``error`` is set when the episode crashed or timed out (it then counts as unsuccessful).
In JSON, non-finite floats are ``null`` (JSON has no NaN), tuples are lists and the stop reason is
its value; rows written before a field existed read back with that field's default.

``schema`` versions what the numbers mean: 2 since PPL weighs progress by ``l`` of the targets
found (schema 1, every row written before the field existed, used the whole route's ``l``). The
batch runner reruns rows of an older schema rather than average two definitions.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from finder.errors import short_repr
from finder.numbers import finite_number
from finder.types import StopReason

ROW_SCHEMA = 2


@dataclass(frozen=True, kw_only=True)
class EpisodeRow:
    """Fields are passed by keyword only: its many numbers side by side are too easy to pass out of order."""

    episode_id: str
    method: str
    success: bool
    progress: float  # targets found / K
    mspl: float  # S * l / max(p, l) of this episode (paper Eq. 7); NaN when l was not computed
    ppl: float  # progress * l_found / max(p, l_found); NaN when l was not computed
    path_length_m: float  # p: the true path driven
    optimal_length_m: float  # l: the optimal route through every target (NaN when not computed)
    decision_steps: int
    sim_time_s: float
    wall_time_s: float
    error: str | None = None
    num_targets: int = 0  # K; 0 = unknown
    targets: tuple[str, ...] = ()
    found: tuple[str, ...] = ()  # declared found by the method and confirmed by the evaluator
    false_claims: tuple[str, ...] = ()  # declared found but not within the success distance
    stop_reason: StopReason | None = None  # None for a crashed row
    world_seed: int | None = None
    seed: int | None = None
    schema: int = 2  # ROW_SCHEMA; rows read without the field are schema 1
    contacts: int = 0  # separate contacts of the robot's body with anything but the floor
    contact_s: float = 0.0  # simulated time spent touching
    config_hash: str | None = None  # of the episode's whole configuration (twin.trials.provenance.config_hash)
    code_version: str | None = None  # the package version and git commit that ran it (twin.trials.provenance)

    @property
    def key(self) -> tuple[str, str]:
        return (self.episode_id, self.method)

    @property
    def failed(self) -> bool:
        return self.error is not None

    @classmethod
    def crashed(
        cls, episode_id: str, method: str, error: str, *, wall_time_s: float = 0.0, num_targets: int = 0
    ) -> EpisodeRow:
        """The row of an episode that raised or timed out: counts as an unsuccessful episode."""
        return cls(
            episode_id=episode_id, method=method, success=False, progress=0.0, mspl=0.0, ppl=0.0,
            path_length_m=math.nan, optimal_length_m=math.nan, decision_steps=0, sim_time_s=0.0,
            wall_time_s=wall_time_s, error=error, num_targets=num_targets,
        )

    def to_json_dict(self) -> dict[str, Any]:
        """A JSON-safe dict (see the module docstring)."""
        out: dict[str, Any] = {}
        for name, value in asdict(self).items():
            if isinstance(value, float) and not math.isfinite(value):
                value = None
            elif isinstance(value, tuple):
                value = list(value)
            elif isinstance(value, StopReason):
                value = value.value
            out[name] = value
        return out

    @classmethod
    def from_json_dict(cls, data: Mapping[str, Any]) -> EpisodeRow:
        """Inverse of ``to_json_dict``; unknown keys and mistyped values are rejected (``ValueError`` naming the
        field), ``None`` floats become NaN."""
        if not isinstance(data, Mapping):
            raise ValueError(f"a row is a JSON object, got {type(data).__name__}")
        names = {f.name for f in fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise ValueError(f"unknown EpisodeRow fields: {sorted(unknown)}")
        for name in ("episode_id", "method", "success", "decision_steps"):
            if name not in data:
                raise ValueError(f"EpisodeRow field {name!r} is missing")
        values = {name: _READERS[name](name, value) for name, value in data.items()}
        values.setdefault("schema", 1)
        return cls(**values)


def _bad(name: str, what: str, value: Any) -> ValueError:
    return ValueError(f"EpisodeRow field {name!r} must be {what}, got {short_repr(value)}")


def _float(name: str, value: Any) -> float:
    if value is None:
        return math.nan
    number = finite_number(value)
    if number is None:
        is_number = isinstance(value, int | float) and not isinstance(value, bool)
        raise _bad(name, "a finite number or null" if is_number else "a number or null", value)
    return number


def _int(name: str, value: Any, optional: bool = False) -> int | None:
    if (value is None and optional) or (isinstance(value, int) and not isinstance(value, bool)):
        return value
    raise _bad(name, "an integer", value)


def _str(name: str, value: Any, optional: bool = False) -> str | None:
    if (value is None and optional) or isinstance(value, str):
        return value
    raise _bad(name, "a string", value)


def _bool(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    raise _bad(name, "true or false", value)


def _labels(name: str, value: Any) -> tuple[str, ...]:
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return tuple(value)
    raise _bad(name, "a list of strings", value)


def _stop_reason(name: str, value: Any) -> StopReason | None:
    if value is None:
        return None
    try:
        return StopReason(value)
    except ValueError:
        raise ValueError(f"EpisodeRow field 'stop_reason': unknown stop reason {short_repr(value)}") from None


def _maybe(read: Callable[..., Any]) -> Callable[[str, Any], Any]:
    return lambda name, value: read(name, value, optional=True)


_READERS: dict[str, Callable[[str, Any], Any]] = {
    "episode_id": _str, "method": _str, "success": _bool, "progress": _float, "mspl": _float, "ppl": _float,
    "path_length_m": _float, "optimal_length_m": _float, "decision_steps": _int, "sim_time_s": _float,
    "wall_time_s": _float, "error": _maybe(_str), "num_targets": _int, "targets": _labels, "found": _labels,
    "false_claims": _labels, "stop_reason": _stop_reason, "world_seed": _maybe(_int), "seed": _maybe(_int),
    "schema": _int, "contacts": _int, "contact_s": _float, "config_hash": _maybe(_str), "code_version": _maybe(_str),
}
