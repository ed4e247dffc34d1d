"""Plain-JSON conversion for the ``/metrics``-style channels (Foxglove parses strict JSON only)."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

# An open JSON schema: Foxglove shows every key; the schema only names the message type.
OBJECT_SCHEMA = json.dumps({"type": "object", "additionalProperties": True}).encode()


def to_jsonable(value: Any) -> Any:
    """Dataclasses, mappings, sequences, numpy scalars/arrays -> JSON types; NaN/inf -> None."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, (list, tuple, set, frozenset)):
        items = sorted(value, key=str) if isinstance(value, (set, frozenset)) else value
        return [to_jsonable(v) for v in items]
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (bool, int, str)):
        return value
    return str(value)


def encode_json(value: Any) -> bytes:
    return json.dumps(to_jsonable(value), allow_nan=False, sort_keys=True).encode()
