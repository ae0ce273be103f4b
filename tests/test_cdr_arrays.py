"""The vectorised CDR decoder agrees with rosbags' deserialiser and declines variable layouts."""

import numpy as np
from rosbags.typesys import Stores, get_typestore

from analysis.sources import cdr_arrays as cdr

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def header(sec, nsec, frame="base"):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), frame_id=frame)


def vec(x, y, z):
    return T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


def test_wrench_and_imu_match_deserialisation():
    rng = np.random.default_rng(0)
    raws, imus = [], []
    for k in range(5):
        f, m = rng.normal(size=3), rng.normal(size=3)
        msg = T["geometry_msgs/msg/WrenchStamped"](header=header(10 + k, 7 * k, "ft_odd"),
                                                   wrench=T["geometry_msgs/msg/Wrench"](force=vec(*f), torque=vec(*m)))
        raws.append(bytes(STORE.serialize_cdr(msg, "geometry_msgs/msg/WrenchStamped")))
        q = rng.normal(size=4)
        imu = T["sensor_msgs/msg/Imu"](header=header(k, 1), orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
                                       orientation_covariance=np.arange(9.0), angular_velocity=vec(*f),
                                       angular_velocity_covariance=np.zeros(9), linear_acceleration=vec(*m),
                                       linear_acceleration_covariance=np.zeros(9))
        imus.append(bytes(STORE.serialize_cdr(imu, "sensor_msgs/msg/Imu")))
    stamps, values = cdr.decode_wrench(raws)
    for k, raw in enumerate(raws):
        msg = STORE.deserialize_cdr(raw, "geometry_msgs/msg/WrenchStamped")
        assert stamps[k] == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        np.testing.assert_array_equal(values["force"][k], [msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z])
        np.testing.assert_array_equal(values["torque"][k], [msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z])
    _, iv = cdr.decode_imu(imus)
    msg = STORE.deserialize_cdr(imus[3], "sensor_msgs/msg/Imu")
    np.testing.assert_array_equal(iv["orientation"][3], [msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w])
    np.testing.assert_array_equal(iv["linear_acceleration"][3], [msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z])


def joint_state(sec, names, pos, vel=(), eff=()):
    return bytes(STORE.serialize_cdr(T["sensor_msgs/msg/JointState"](header=header(sec, 0), name=list(names),
                                     position=np.asarray(pos, float), velocity=np.asarray(vel, float),
                                     effort=np.asarray(eff, float)), "sensor_msgs/msg/JointState"))


def test_joint_states_fast_path_and_fallbacks():
    names = ("a", "bb", "ccc")
    raws = [joint_state(k, names, [k, 2 * k, 3 * k], [1, 1, 1]) for k in range(1, 4)]
    stamps, got, blocks = cdr.decode_joint_states(raws)
    assert got == names and set(blocks) == {"position", "velocity"}
    np.testing.assert_array_equal(blocks["position"][2], [3, 6, 9])
    np.testing.assert_array_equal(stamps, [10**9, 2 * 10**9, 3 * 10**9])
    # same length but different names -> not one layout
    assert cdr.decode_joint_states([joint_state(1, names, [0, 0, 0]), joint_state(2, ("a", "bb", "ccd"), [0, 0, 0])]) is None
    # different lengths -> fall back
    assert cdr.decode_joint_states([joint_state(1, names, [0, 0, 0]), joint_state(2, names, [0, 0, 0], [1, 1, 1])]) is None


def test_point_stamped():
    raws = [bytes(STORE.serialize_cdr(T["geometry_msgs/msg/PointStamped"](
        header=header(k, 5, "world"), point=T["geometry_msgs/msg/Point"](x=k, y=-k, z=0.5)), "geometry_msgs/msg/PointStamped"))
        for k in range(4)]
    stamps, values = cdr.decode_stamped_vector(raws)
    np.testing.assert_array_equal(values[3], [3, -3, 0.5])
    assert stamps[2] == 2 * 10**9 + 5
