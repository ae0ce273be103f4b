"""The monitor's direct CDR field reads agree with the full deserialiser (rosbags) for any frame id length."""

from __future__ import annotations

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from conductor.run.cdr_fields import imu_fields, wrench_fields

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def _header(frame: str):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=12, nanosec=345), frame_id=frame)


def _vec(v):
    return T["geometry_msgs/msg/Vector3"](x=v[0], y=v[1], z=v[2])


@pytest.mark.parametrize("frame", ["", "l", "left_ankle", "left_ankle_ft_sensor", "x" * 7, "x" * 8])
def test_wrench_fields_match_the_deserialiser(frame: str) -> None:
    rng = np.random.default_rng(len(frame))
    f, t = rng.normal(size=3), rng.normal(size=3)
    msg = T["geometry_msgs/msg/WrenchStamped"](header=_header(frame),
                                                wrench=T["geometry_msgs/msg/Wrench"](force=_vec(f), torque=_vec(t)))
    raw = bytes(STORE.serialize_cdr(msg, "geometry_msgs/msg/WrenchStamped"))
    force, torque = wrench_fields(raw)
    assert force == tuple(f) and torque == tuple(t)


@pytest.mark.parametrize("frame", ["", "imu", "base_imu_link", "x" * 4, "x" * 11])
def test_imu_fields_match_the_deserialiser(frame: str) -> None:
    rng = np.random.default_rng(7 + len(frame))
    q, w = rng.normal(size=4), rng.normal(size=3)
    msg = T["sensor_msgs/msg/Imu"](
        header=_header(frame), orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
        orientation_covariance=rng.normal(size=9), angular_velocity=_vec(w),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=_vec(rng.normal(size=3)),
        linear_acceleration_covariance=np.zeros(9))
    raw = bytes(STORE.serialize_cdr(msg, "sensor_msgs/msg/Imu"))
    orientation, rate = imu_fields(raw)
    assert orientation == tuple(q) and rate == tuple(w)


def test_big_endian_or_short_messages_are_left_to_the_deserialiser() -> None:
    msg = T["geometry_msgs/msg/WrenchStamped"](header=_header("f"), wrench=T["geometry_msgs/msg/Wrench"](
        force=_vec((1.0, 2.0, 3.0)), torque=_vec((4.0, 5.0, 6.0))))
    raw = bytes(STORE.serialize_cdr(msg, "geometry_msgs/msg/WrenchStamped", little_endian=False))
    assert wrench_fields(raw) is None
    assert wrench_fields(b"\x00\x01\x00\x00") is None
    assert imu_fields(raw[:30]) is None
