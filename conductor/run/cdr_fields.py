"""The few fields the live monitor reads, straight from raw little-endian CDR (no message objects).

The monitor looks at every wrench and IMU sample: deserialising each into a message object cost about a tenth of
the conductor's time at the default rates, more than taking it from DDS. These read the fixed-layout part of a
`geometry_msgs/WrenchStamped` and a `sensor_msgs/Imu` after the header's frame id; None means "not little-endian
CDR or too short", and the caller falls back to the full deserialiser.
"""

from __future__ import annotations

import struct

_HEADER = 4  # CDR encapsulation header; alignment counts from after it
_U32 = struct.Struct("<I")
_SIX = struct.Struct("<6d")
_IMU = struct.Struct("<4d72x3d")  # orientation xyzw, its covariance (9 doubles, skipped), angular velocity xyz


def _after_frame_id(raw: bytes) -> int | None:
    """Offset (in `raw`) of the first 8-aligned field after the header, None if this is not LE CDR."""
    if len(raw) < _HEADER + 12 or raw[1] != 1:
        return None
    length = _U32.unpack_from(raw, _HEADER + 8)[0]
    end = 8 + 4 + length  # payload offset after stamp (8) and the frame id's length and bytes
    return _HEADER + (end + 7) // 8 * 8


def wrench_fields(raw: bytes) -> tuple[tuple[float, float, float], tuple[float, float, float]] | None:
    """(force, torque) of a raw WrenchStamped."""
    at = _after_frame_id(raw)
    if at is None or len(raw) < at + _SIX.size:
        return None
    fx, fy, fz, tx, ty, tz = _SIX.unpack_from(raw, at)
    return (fx, fy, fz), (tx, ty, tz)


def imu_fields(raw: bytes) -> tuple[tuple[float, float, float, float], tuple[float, float, float]] | None:
    """(orientation x, y, z, w; angular velocity) of a raw Imu."""
    at = _after_frame_id(raw)
    if at is None or len(raw) < at + _IMU.size:
        return None
    x, y, z, w, wx, wy, wz = _IMU.unpack_from(raw, at)
    return (x, y, z, w), (wx, wy, wz)
