"""Which ROS message types exist: the ROS 2 Jazzy type store of rosbags, so no ROS install is needed.

The names are read from the store's source (the keys of its FIELDDEFS) rather than by building the store, which
defines some 700 message classes (about 0.3 s at every start of a command that validates a config); the built
store is the fallback should a rosbags release lay its source out otherwise.
"""

from __future__ import annotations

import ast
import importlib.util
from functools import lru_cache
from pathlib import Path

STORE_MODULE = "typesys/stores/ros2_jazzy.py"  # under the rosbags package


def names_in_store_source(source: str) -> frozenset[str]:
    """The message type names a rosbags store module defines (its FIELDDEFS keys); empty when it has none."""
    for node in ast.parse(source).body:
        if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.target.id == "FIELDDEFS"
                and isinstance(node.value, ast.Dict)):
            return frozenset(k.value for k in node.value.keys if isinstance(k, ast.Constant) and isinstance(k.value, str))
    return frozenset()


def store_source() -> Path | None:
    """The Jazzy store module of the installed rosbags, found without importing it."""
    spec = importlib.util.find_spec("rosbags")
    for location in (spec.submodule_search_locations or []) if spec else []:
        path = Path(location) / STORE_MODULE
        if path.is_file():
            return path
    return None


def built_store_names() -> frozenset[str]:
    """The names of the Jazzy store as rosbags builds it."""
    from rosbags.typesys import Stores, get_typestore

    return frozenset(get_typestore(Stores.ROS2_JAZZY).types)


@lru_cache(maxsize=1)
def _known() -> frozenset[str]:
    path = store_source()
    return (names_in_store_source(path.read_text(encoding="utf-8")) if path else frozenset()) or built_store_names()


def normalise_type(msgtype: str) -> str:
    """`sensor_msgs/Imu` -> `sensor_msgs/msg/Imu`; full names pass through unchanged."""
    parts = msgtype.strip().split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return msgtype.strip()


def is_known_type(msgtype: str) -> bool:
    """True when `msgtype` (full form) is a message type of ROS 2 Jazzy."""
    return msgtype in _known()
