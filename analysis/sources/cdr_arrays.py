"""Vectorised decoding of fixed-layout CDR messages (the fast path of the bag reader).

A topic whose messages all have the same byte length and the same non-numeric bytes (frame ids, joint names)
has one layout, so its stamps and float64 fields sit at fixed offsets: stacking the raw messages into an
(n, L) byte matrix decodes the whole topic with a few numpy views instead of one Python object per message.
Covers std_msgs Header-stamped WrenchStamped, Imu, Odometry and JointState (little-endian CDR, as every ROS 2
middleware writes). Returns None whenever a topic does not fit, and the caller deserialises message by message.
"""

from __future__ import annotations

import numpy as np

HEADER_BYTES = 4  # CDR encapsulation header; alignment counts from after it

Blocks = dict[str, np.ndarray]
"""Named (n, k) value blocks of n messages (`force`, `torque`, `position`, ...)."""


def _align(offset: int, size: int) -> int:
    return (offset + size - 1) // size * size


def _matrix(raws: list[bytes]) -> np.ndarray | None:
    if not raws:
        return None
    length = len(raws[0])
    if length < HEADER_BYTES + 12 or len(set(map(len, raws))) != 1:
        return None
    mat = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), length)
    if mat[0, 0] != 0 or mat[0, 1] != 1:  # CDR_LE only
        return None
    return mat


def _u32(mat: np.ndarray, pos: int) -> int:
    """A uint32 at payload offset `pos` of the first message."""
    return int(mat[0, HEADER_BYTES + pos: HEADER_BYTES + pos + 4].view("<u4")[0])


def _f64(mat: np.ndarray, pos: int, count: int) -> np.ndarray:
    start = HEADER_BYTES + pos
    return np.ascontiguousarray(mat[:, start: start + 8 * count]).view("<f8").reshape(mat.shape[0], count)


def _same(mat: np.ndarray, start: int, stop: int) -> bool:
    """Whether payload bytes [start, stop) are identical in every message."""
    block = mat[:, HEADER_BYTES + start: HEADER_BYTES + stop]
    return bool(np.all(block == block[0]))


def _header(mat: np.ndarray) -> tuple[np.ndarray, int] | None:
    """(stamps in ns, payload offset after the header) of stamped messages with a constant frame id."""
    frame_len = _u32(mat, 8)
    end = 12 + frame_len
    if HEADER_BYTES + end > mat.shape[1] or not _same(mat, 8, end):
        return None
    sec = np.ascontiguousarray(mat[:, 4:8]).view("<i4").astype(np.int64)[:, 0]
    nsec = np.ascontiguousarray(mat[:, 8:12]).view("<u4").astype(np.int64)[:, 0]
    return sec * 1_000_000_000 + nsec, end


def _stamped(raws: list[bytes]) -> tuple[np.ndarray, np.ndarray, int] | None:
    """(message matrix, stamps in ns, payload offset after the header) of same-length stamped messages, or None."""
    mat = _matrix(raws)
    if mat is None:
        return None
    head = _header(mat)
    return None if head is None else (mat, *head)


def _string_end(mat: np.ndarray, pos: int) -> int:
    pos = _align(pos, 4)
    return pos + 4 + _u32(mat, pos)


def decode_wrench(raws: list[bytes]) -> tuple[np.ndarray, Blocks] | None:
    """WrenchStamped -> (stamps, {'force', 'torque'}) or None."""
    stamped = _stamped(raws)
    if stamped is None:
        return None
    mat, stamps, pos = stamped
    pos = _align(pos, 8)
    if HEADER_BYTES + pos + 48 != mat.shape[1]:
        return None
    vals = _f64(mat, pos, 6)
    return stamps, {"force": vals[:, :3], "torque": vals[:, 3:]}


def decode_imu(raws: list[bytes]) -> tuple[np.ndarray, Blocks] | None:
    """Imu -> (stamps, {'orientation', 'angular_velocity', 'linear_acceleration'}) or None."""
    stamped = _stamped(raws)
    if stamped is None:
        return None
    mat, stamps, pos = stamped
    pos = _align(pos, 8)
    if HEADER_BYTES + pos + 8 * 37 != mat.shape[1]:
        return None
    vals = _f64(mat, pos, 37)
    return stamps, {"orientation": vals[:, 0:4], "angular_velocity": vals[:, 13:16],
                    "linear_acceleration": vals[:, 25:28]}


def decode_odometry(raws: list[bytes]) -> tuple[np.ndarray, Blocks] | None:
    """Odometry -> (stamps, {'position', 'orientation', 'linear', 'angular'}) or None."""
    stamped = _stamped(raws)
    if stamped is None:
        return None
    mat, stamps, pos = stamped
    end = _string_end(mat, pos)
    if HEADER_BYTES + end > mat.shape[1] or not _same(mat, pos, end):
        return None
    pos = _align(end, 8)
    if HEADER_BYTES + pos + 8 * 85 != mat.shape[1]:
        return None
    vals = _f64(mat, pos, 85)
    return stamps, {"position": vals[:, 0:3], "orientation": vals[:, 3:7], "linear": vals[:, 43:46],
                    "angular": vals[:, 46:49]}


def decode_joint_states(raws: list[bytes]) -> tuple[np.ndarray, tuple[str, ...], Blocks] | None:
    """JointState with constant names -> (stamps, names, {'position', 'velocity'?, 'effort'?}) or None."""
    stamped = _stamped(raws)
    if stamped is None:
        return None
    mat, stamps, pos = stamped
    pos = _align(pos, 4)
    count = _u32(mat, pos)
    names = []
    cursor = pos + 4
    for _ in range(count):
        cursor = _align(cursor, 4)
        length = _u32(mat, cursor)
        start = HEADER_BYTES + cursor + 4
        if start + length > mat.shape[1]:
            return None
        names.append(bytes(mat[0, start: start + length - 1]).decode())
        cursor += 4 + length
    if not _same(mat, pos, cursor):
        return None
    blocks: Blocks = {}
    for key in ("position", "velocity", "effort"):
        cursor = _align(cursor, 4)
        if HEADER_BYTES + cursor + 4 > mat.shape[1]:
            return None
        size = _u32(mat, cursor)
        if not _same(mat, cursor, cursor + 4):
            return None
        cursor += 4
        if size:
            cursor = _align(cursor, 8)
            if HEADER_BYTES + cursor + 8 * size > mat.shape[1]:
                return None
            blocks[key] = _f64(mat, cursor, size)
            cursor += 8 * size
    if HEADER_BYTES + cursor != mat.shape[1]:
        return None
    return stamps, tuple(names), blocks


def decode_stamped_vector(raws: list[bytes], count: int = 3) -> tuple[np.ndarray, np.ndarray] | None:
    """PointStamped / Vector3Stamped (a Header and `count` float64) -> (stamps, (n, count)) or None."""
    stamped = _stamped(raws)
    if stamped is None:
        return None
    mat, stamps, pos = stamped
    pos = _align(pos, 8)
    if HEADER_BYTES + pos + 8 * count != mat.shape[1]:
        return None
    return stamps, _f64(mat, pos, count)
