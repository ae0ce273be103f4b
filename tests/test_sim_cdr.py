"""The CDR batch encoder writes what rclpy would serialise for the same messages (alignment padding aside:
rclpy leaves it uninitialised, so messages are compared after deserialising)."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message

from sim.cdr import CdrBatch, CdrLayoutError, rows_as_bytes


def test_joint_state_batch_matches_rclpy_serialisation():
    from sensor_msgs.msg import JointState

    def fill(m, v):
        m.position, m.velocity = v[:3].tolist(), v[3:].tolist()

    template = JointState()
    template.name = ["hip", "knee", "ankle"]
    enc = CdrBatch(template, 6, fill)
    rng = np.random.default_rng(0)
    values = rng.normal(size=(4, 6))
    stamps = np.array([0, 999_999_999, 1_000_000_000, 1_797_000_000_123_456_789])
    rows = rows_as_bytes(enc.encode(stamps, values))
    for k, raw in enumerate(rows):
        m = JointState()
        m.name = ["hip", "knee", "ankle"]
        m.header.stamp.sec, m.header.stamp.nanosec = int(stamps[k] // 10**9), int(stamps[k] % 10**9)
        fill(m, values[k])
        assert deserialize_message(raw, JointState) == m
    back = deserialize_message(rows[3], JointState)
    assert back.header.stamp.nanosec == 123_456_789 and back.position[1] == values[3, 1]


def test_imu_and_odometry_skip_their_covariances():
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu

    from sim.sensors import _fill_imu, _fill_odom

    for msg_type, fill, n in ((Imu, _fill_imu, 10), (Odometry, _fill_odom, 13)):
        template = msg_type()
        template.header.frame_id = "base_link"
        enc = CdrBatch(template, n, fill)
        values = np.arange(2 * n, dtype=float).reshape(2, n) + 0.5
        rows = rows_as_bytes(enc.encode(np.array([5, 6]), values))
        for k in range(2):
            m = msg_type()
            m.header.frame_id = "base_link"
            m.header.stamp.nanosec = 5 + k
            fill(m, values[k])
            assert deserialize_message(rows[k], msg_type) == m


def test_values_written_out_of_order_are_refused():
    from geometry_msgs.msg import PointStamped

    def backwards(m, v):
        m.point.z, m.point.y, m.point.x = (float(x) for x in v)

    with pytest.raises(CdrLayoutError, match="order"):
        CdrBatch(PointStamped(), 3, backwards)


def test_rows_read_back_with_rosbags_as_the_recorder_writes_them():
    from rosbags.typesys import Stores, get_typestore
    from sensor_msgs.msg import JointState

    from sim import sensors

    store = get_typestore(Stores.ROS2_JAZZY)
    template = JointState()
    template.name = [f"j{i}" for i in range(3)]
    enc = CdrBatch(template, 6, sensors._fill_js)
    raw = rows_as_bytes(enc.encode(np.array([7]), np.arange(6.0)[None]))[0]
    msg = store.deserialize_cdr(raw, "sensor_msgs/msg/JointState")
    assert msg.header.stamp.nanosec == 7 and msg.velocity.tolist() == [3.0, 4.0, 5.0] and len(msg.effort) == 0
