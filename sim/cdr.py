"""Pre-serialised CDR batches: many messages of one type as one (k, L) byte array built from a template.

A message whose strings and sequence lengths never change (frame ids, joint names) has a fixed CDR layout,
so it is serialised once with marker values to find where its stamp and its float64 fields sit; a batch is
then the template tiled k times with the stamps and values written in column blocks by numpy. Publishing the
rows as `bytes` goes through rclpy's `publish_raw`, with no per-message Python message object.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message

SEC_MARK = 0x5A17C0DE
NSEC_MARK = 0x3C0FFEE5
Fill = Callable[[object, np.ndarray], None]


class CdrLayoutError(ValueError):
    """A template whose marker values cannot be found exactly once in its serialisation."""


@dataclass(frozen=True)
class Block:
    """A run of consecutive float64 fields: its byte offset and the value columns it holds."""

    offset: int
    first: int
    count: int


def _markers(n: int) -> np.ndarray:
    """n distinct float64 values unlikely to occur in a serialised message by chance."""
    return 1.2345678901234567e200 * (1.0 + np.arange(1, n + 1) * 1e-6)


def _find_once(blob: bytes, pattern: bytes, what: str) -> int:
    at = blob.find(pattern)
    if at < 0 or blob.find(pattern, at + 1) >= 0:
        raise CdrLayoutError(f"cannot locate {what} in the serialised template")
    return at


def _exact_length(blob: bytes, msg_type: type) -> int:
    """The length of the message's data without the trailing alignment padding `serialize_message` adds.

    rclpy pads the buffer's end to 8 bytes; what rmw publishes (and rosbags reads back) ends with the data,
    so the template is cut to the shortest prefix that still deserialises.
    """
    size = len(blob)
    while size > 4:
        try:
            deserialize_message(blob[:size - 1], msg_type)
        except Exception:  # noqa: BLE001 - any failure means the shorter prefix is no whole message
            break
        size -= 1
    return size


def _blocks(offsets: list[int]) -> tuple[Block, ...]:
    """Consecutive float64 offsets merged into blocks."""
    blocks: list[Block] = []
    first = 0
    for i in range(1, len(offsets) + 1):
        if i == len(offsets) or offsets[i] != offsets[i - 1] + 8:
            blocks.append(Block(offsets[first], first, i - first))
            first = i
    return tuple(blocks)


class CdrBatch:
    """Serialises batches of one message type whose header stamp and `n` float64 values vary per message."""

    def __init__(self, template: object, n: int, fill: Fill) -> None:
        """`fill(msg, values)` writes the n values (a float array) into the message's fields."""
        self.n = n
        msg = template
        msg.header.stamp.sec, msg.header.stamp.nanosec = SEC_MARK, NSEC_MARK
        marks = _markers(n)
        fill(msg, marks)
        blob = serialize_message(msg)
        self.sec_at = _find_once(blob, np.uint32(SEC_MARK).tobytes(), "header.stamp.sec")
        self.nsec_at = _find_once(blob, np.uint32(NSEC_MARK).tobytes(), "header.stamp.nanosec")
        offsets = [_find_once(blob, np.float64(v).tobytes(), f"value {i}") for i, v in enumerate(marks)]
        if offsets != sorted(offsets):
            raise CdrLayoutError("fill() must write the values in serialisation order")
        self.blocks = _blocks(offsets)
        self.size = _exact_length(blob, type(msg))
        if max([self.sec_at, self.nsec_at, *offsets]) + 8 > self.size + 4:
            raise CdrLayoutError("a marker lies in the trailing padding")
        self.template = np.frombuffer(blob[:self.size], dtype=np.uint8)

    def encode(self, stamps_ns: np.ndarray, values: np.ndarray) -> np.ndarray:
        """The (k, L) uint8 CDR rows of k messages: stamps (k,) in ns and values (k, n)."""
        k = len(stamps_ns)
        out = np.tile(self.template, (k, 1))
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        sec = (stamps // 1_000_000_000).astype("<i4")
        nsec = (stamps % 1_000_000_000).astype("<u4")
        out[:, self.sec_at:self.sec_at + 4] = sec.view(np.uint8).reshape(k, 4)
        out[:, self.nsec_at:self.nsec_at + 4] = nsec.view(np.uint8).reshape(k, 4)
        vals = np.ascontiguousarray(values, dtype="<f8").reshape(k, self.n)
        raw = vals.view(np.uint8)
        for b in self.blocks:
            out[:, b.offset:b.offset + 8 * b.count] = raw[:, 8 * b.first:8 * (b.first + b.count)]
        return out


def rows_as_bytes(rows: np.ndarray) -> list[bytes]:
    """The rows of a (k, L) uint8 array as k `bytes` objects (what rclpy's raw publish takes)."""
    blob = rows.tobytes()
    size = rows.shape[1]
    return [blob[i:i + size] for i in range(0, len(blob), size)]
