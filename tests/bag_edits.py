"""Damaged copies of a clean bag, made the way a broken driver, converter or recorder leaves them.

`rewrite(src, dst, ...)` copies a rosbag2 message by message (log times kept): topics renamed, messages of some
topics deserialised and edited (`edit(topic, msg) -> msg`), messages dropped (`keep(topic, log_ns)`), the custom
data updated. Only edited topics are deserialised, so a copy of a simulated trial takes about a second.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_JAZZY)
Edit = Callable[[str, Any], Any]


def rewrite(src: Path, dst: Path, *, rename: Mapping[str, str] | None = None, edit: Edit | None = None,
            edited: tuple[str, ...] = (), keep: Callable[[str, int], bool] | None = None,
            custom: Mapping[str, str] | None = None) -> Path:
    """Copy the bag `src` to `dst` with the changes of the module docstring (`edit` sees only `edited` topics)."""
    rename = dict(rename or {})
    with Reader(src) as reader:
        writer = Writer(dst, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
        for key, value in {**(reader.storage.metadata.custom or {}), **(custom or {})}.items():
            writer.set_custom_data(key, str(value))
        writer.open()
        conns = {c.id: writer.add_connection(rename.get(c.topic, c.topic), c.msgtype, typestore=STORE)
                 for c in reader.connections}
        for conn, log_ns, data in reader.messages():
            if keep is not None and not keep(conn.topic, log_ns):
                continue
            if edit is not None and conn.topic in edited:
                msg = edit(conn.topic, STORE.deserialize_cdr(data, conn.msgtype))
                data = STORE.serialize_cdr(msg, conn.msgtype)
            writer.write(conns[conn.id], log_ns, data)
        writer.close()
    return dst


def with_stamp(msg: Any, shift_ns: int) -> Any:
    """`msg` with its header stamp moved by `shift_ns`."""
    stamp = msg.header.stamp
    ns = stamp.sec * 10**9 + stamp.nanosec + shift_ns
    new_stamp = dataclasses.replace(stamp, sec=ns // 10**9, nanosec=ns % 10**9)
    return dataclasses.replace(msg, header=dataclasses.replace(msg.header, stamp=new_stamp))


def scaled_torques(msg: Any, factor: float) -> Any:
    """A WrenchStamped with its torques times `factor` (N m read as N·mm: 1000)."""
    torque = msg.wrench.torque
    scaled = dataclasses.replace(torque, x=torque.x * factor, y=torque.y * factor, z=torque.z * factor)
    return dataclasses.replace(msg, wrench=dataclasses.replace(msg.wrench, torque=scaled))


def scaled_joints(msg: Any, position: float = 1.0, velocity: float = 1.0) -> Any:
    """A JointState with positions and velocities times the factors (radians written as degrees: 180/π)."""
    return dataclasses.replace(msg, position=np.asarray(msg.position) * position,
                               velocity=np.asarray(msg.velocity) * velocity)


def stamp_ns(msg: Any) -> int:
    """A message's header stamp in ns."""
    return int(msg.header.stamp.sec) * 10**9 + int(msg.header.stamp.nanosec)


def bag_times(src: Path) -> tuple[int, int]:
    """(first, last) log time of a bag, ns."""
    with Reader(src) as reader:
        return reader.start_time, reader.end_time
