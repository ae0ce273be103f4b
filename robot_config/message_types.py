"""Which ROS message types exist: the ROS 2 Jazzy type store of rosbags, so no ROS install is needed."""

from __future__ import annotations

from functools import lru_cache

from rosbags.typesys import Stores, get_typestore


@lru_cache(maxsize=1)
def _known() -> frozenset[str]:
    return frozenset(get_typestore(Stores.ROS2_JAZZY).types)


def normalise_type(msgtype: str) -> str:
    """`sensor_msgs/Imu` -> `sensor_msgs/msg/Imu`; full names pass through unchanged."""
    parts = msgtype.strip().split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return msgtype.strip()


def is_known_type(msgtype: str) -> bool:
    """True when `msgtype` (full form) is a message type of ROS 2 Jazzy."""
    return msgtype in _known()
