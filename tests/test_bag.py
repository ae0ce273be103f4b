"""Bag reader: rosbag2 MCAP / sqlite3 and ROS 1 bags written from synthetic signals, and every error message."""

import json

import numpy as np
import pytest

from analysis.sources.bag import BagTopics, read_bag
from analysis.sources.errors import SourceError
from testkit import synthetic_trial as st


def check_signals(trial, truth):
    t = trial.t
    # wrench time base: 1 kHz stamps from 0
    np.testing.assert_allclose(np.diff(t), 1e-3, atol=1e-9)
    fl, fr = st.vertical_loads(truth.sched, t, truth.weight)
    np.testing.assert_allclose(trial.left.force[:, 2], fl, atol=1e-9)
    np.testing.assert_allclose(trial.right.force[:, 2], fr, atol=1e-9)
    cx = st.cop_offsets(truth.sched.left, t)
    np.testing.assert_allclose(trial.left.torque[:, 1], -cx * fl, atol=1e-9)
    np.testing.assert_allclose(trial.q[:, 7:], np.tile(truth.stance_q, (t.size, 1)))
    assert trial.joint_names == st.joint_names()
    np.testing.assert_allclose(trial.imu.orientation, np.tile([0, 0, 0, 1.0], (t.size, 1)))
    np.testing.assert_allclose(trial.imu.linear_acceleration[:, 2], 9.81)
    assert not trial.has_base_pose and np.all(np.isnan(trial.q[:, :7]))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_rosbag2_round_trip(tmp_path, storage):
    custom = {"session": "s1", "ratio": "0.25", "attempt": "2", "outcome": "success"}
    truth = st.write_bag(tmp_path / "bag", duration=4.0, storage=storage, custom=custom)
    trial = read_bag(tmp_path / "bag")
    check_signals(trial, truth)
    assert {k: trial.meta[k] for k in custom} == custom
    assert trial.v is not None and np.all(trial.v[:, 6:] == 0)


def test_ros1_bag(tmp_path):
    truth = st.write_bag(tmp_path / "trial.bag", duration=3.0, storage="ros1")
    check_signals(read_bag(tmp_path / "trial.bag"), truth)


def test_bare_mcap_file_and_uniform_rate(tmp_path):
    st.write_bag(tmp_path / "bag", duration=3.0)
    mcap = next((tmp_path / "bag").glob("*.mcap"))
    trial = read_bag(mcap, rate=200.0)
    np.testing.assert_allclose(np.diff(trial.t), 0.005, atol=1e-12)


def test_joint_order_follows_model(tmp_path):
    st.write_bag(tmp_path / "bag", duration=2.0)
    order = ("right_knee", "left_hip_pitch")
    trial = read_bag(tmp_path / "bag", joint_names=order)
    np.testing.assert_allclose(trial.q[0, 7:], [0.4, -0.2])


def test_missing_topic(tmp_path):
    st.write_bag(tmp_path / "bag", duration=2.0)
    with pytest.raises(SourceError, match="missing topic /left_foot_ft"):
        read_bag(tmp_path / "bag", BagTopics(left_wrench="/left_foot_ft"))


def test_wrong_type(tmp_path):
    st.write_bag(tmp_path / "bag", duration=2.0)
    with pytest.raises(SourceError, match="topic /base_imu has type sensor_msgs/msg/Imu, expected geometry_msgs/msg/WrenchStamped"):
        read_bag(tmp_path / "bag", BagTopics(left_wrench="/base_imu", imu=None))


def test_missing_joint(tmp_path):
    st.write_bag(tmp_path / "bag", duration=2.0)
    with pytest.raises(SourceError, match="lack joint.*neck"):
        read_bag(tmp_path / "bag", joint_names=("left_knee", "neck"))


def mutator(topic, kind):
    def mutate(name, stamps, rows):
        if name != topic:
            return stamps, rows
        stamps, rows = stamps.copy(), rows.copy()
        if kind == "duplicate":
            stamps[10] = stamps[9]
        elif kind == "backwards":
            stamps[10] = stamps[8]
        elif kind == "nan":
            rows[20, 2] = np.nan
        return stamps, rows
    return mutate


@pytest.mark.parametrize("storage", ["mcap", "ros1"])
@pytest.mark.parametrize(
    "topic, kind, match",
    [
        ("/right_ankle_ft", "duplicate", r"/right_ankle_ft.*duplicate header.stamp at message 10"),
        ("/joint_states", "backwards", r"/joint_states.*non-monotonic header.stamp at message 10"),
        ("/left_ankle_ft", "nan", r"/left_ankle_ft.*non-finite force at message 20"),
    ],
)
def test_malformed_streams(tmp_path, storage, topic, kind, match):
    path = tmp_path / ("trial.bag" if storage == "ros1" else "bag")
    st.write_bag(path, duration=1.0, storage=storage, mutate=mutator(topic, kind))
    with pytest.raises(SourceError, match=match):
        read_bag(path)


def test_truncated_mcap(tmp_path):
    st.write_bag(tmp_path / "bag", duration=3.0)
    mcap = next((tmp_path / "bag").glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    with pytest.raises(SourceError, match="truncated"):
        read_bag(tmp_path / "bag")


def test_not_a_bag(tmp_path):
    with pytest.raises(SourceError, match="no such file"):
        read_bag(tmp_path / "nothing")
    (tmp_path / "junk.bag").write_bytes(b"not a bag at all")
    with pytest.raises(SourceError, match="cannot open bag"):
        read_bag(tmp_path / "junk.bag")


def test_topics_from_config():
    from pathlib import Path

    import robot_config

    path = Path(__file__).resolve().parents[1] / "configs" / "robots" / "sim-reemc.yaml"
    if not path.is_file():
        pytest.skip("sim-reemc config not present")
    topics = BagTopics.from_config(robot_config.load_robot_config(path).config)
    assert topics.left_wrench == "/left_ankle_ft" and "/sim/ground_truth/cop" in topics.extras


def test_odometry_extras_and_strings(tmp_path):
    truth = st.write_bag(tmp_path / "bag", duration=3.0, extras=True)
    topics = BagTopics(odometry="/odom", extras=("/sim/ground_truth/cop", "/i3sa/events"))
    trial = read_bag(tmp_path / "bag", topics)
    assert trial.has_base_pose
    np.testing.assert_allclose(trial.q[:, :7], np.tile([0, 0, truth.base_height, 0, 0, 0, 1], (trial.n, 1)))
    np.testing.assert_allclose(trial.v[:, :6], 0.0)
    t_gt, cop = trial.extras["/sim/ground_truth/cop"]
    assert cop.shape == (t_gt.size, 3) and np.isclose(t_gt[1] - t_gt[0], 0.01)
    ((t_event, text),) = json.loads(trial.meta["/i3sa/events"])
    assert np.isclose(t_event, 0.5) and json.loads(text) == {"kind": "command_sent"}


def test_quaternions_are_slerped(tmp_path):
    def spin(name, stamps, rows):
        if name != "/base_imu":
            return stamps, rows
        rows = rows.copy()
        yaw = 0.8 * (stamps - stamps[0]) * 1e-9  # constant rate about z: slerp is exact
        rows[:, 2], rows[:, 3] = np.sin(yaw / 2), np.cos(yaw / 2)
        return stamps, rows

    st.write_bag(tmp_path / "bag", duration=2.0, mutate=spin)
    trial = read_bag(tmp_path / "bag", rate=333.0)
    yaw = 0.8 * trial.t
    np.testing.assert_allclose(trial.imu.orientation, np.column_stack([0 * yaw, 0 * yaw, np.sin(yaw / 2), np.cos(yaw / 2)]), atol=1e-9)


def test_truncated_sqlite3(tmp_path):
    st.write_bag(tmp_path / "bag", duration=2.0, storage="sqlite3")
    db3 = next((tmp_path / "bag").glob("*.db3"))
    data = db3.read_bytes()
    db3.write_bytes(data[: len(data) // 3])
    with pytest.raises(SourceError, match=r"bag.*(truncated|cannot)"):
        read_bag(tmp_path / "bag")


def test_empty_topic_is_named(tmp_path):
    def drop(name, stamps, rows):
        return (stamps[:1], rows[:1]) if name == "/right_ankle_ft" else (stamps, rows)

    st.write_bag(tmp_path / "bag", duration=1.0, mutate=drop)
    with pytest.raises(SourceError, match="/right_ankle_ft has 1 message"):
        read_bag(tmp_path / "bag")


def test_streams_that_do_not_overlap(tmp_path):
    def late(name, stamps, rows):
        return (stamps + 10**10, rows) if name == "/joint_states" else (stamps, rows)

    st.write_bag(tmp_path / "bag", duration=1.0, mutate=late)
    with pytest.raises(SourceError, match="/left_ankle_ft covers .* but /joint_states .* out of step"):
        read_bag(tmp_path / "bag")


def test_zero_quaternion_and_bad_rate(tmp_path):
    def zero(name, stamps, rows):
        if name != "/base_imu":
            return stamps, rows
        rows = rows.copy()
        rows[5, :4] = 0.0
        return stamps, rows

    st.write_bag(tmp_path / "bag", duration=1.0, mutate=zero)
    with pytest.raises(SourceError, match="/base_imu.*bad orientation"):
        read_bag(tmp_path / "bag")
    with pytest.raises(SourceError, match="rate must be positive"):
        read_bag(tmp_path / "bag", rate=-5.0)
