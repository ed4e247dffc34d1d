"""A hand-encoded ONNX model (protobuf wire format; the onnx package is not a dependency): a graph that
takes an image batch ``images`` and returns a fixed YOLO head ``output0``, for plumbing tests."""

from __future__ import annotations

import numpy as np


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        byte, n = n & 0x7F, n >> 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _int(field: int, value: int) -> bytes:
    return _varint(field << 3) + _varint(value)


def _bytes(field: int, payload: bytes | str) -> bytes:
    data = payload.encode() if isinstance(payload, str) else payload
    return _varint(field << 3 | 2) + _varint(len(data)) + data


def _value_info(name: str, dims: tuple[int | str, ...]) -> bytes:
    shape = b"".join(_bytes(1, _int(1, d) if isinstance(d, int) else _bytes(2, d)) for d in dims)
    tensor_type = _int(1, 1) + _bytes(2, shape)  # elem_type FLOAT
    return _bytes(1, name) + _bytes(2, _bytes(1, tensor_type))


def constant_head_model(head: np.ndarray, input_dims: tuple[int | str, ...] = ("n", 3, "h", "w")) -> bytes:
    """ModelProto bytes: ``output0`` = ``head`` (float32), whatever ``images`` (``input_dims``) holds."""
    a = np.ascontiguousarray(head, dtype="<f4")
    tensor = b"".join(_int(1, d) for d in a.shape) + _int(2, 1) + _bytes(9, a.tobytes())
    attribute = _bytes(1, "value") + _bytes(5, tensor) + _int(20, 4)  # type TENSOR
    node = _bytes(2, "output0") + _bytes(4, "Constant") + _bytes(5, attribute)
    graph = (_bytes(1, node) + _bytes(2, "tiny_yolo") + _bytes(11, _value_info("images", input_dims))
             + _bytes(12, _value_info("output0", a.shape)))
    opset = _bytes(1, "") + _int(2, 13)
    return _int(1, 8) + _bytes(2, "finder-tests") + _bytes(7, graph) + _bytes(8, opset)


