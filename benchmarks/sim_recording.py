"""A simulated-robot trial recorded into an MCAP bag offline, the way `sim.node` publishes it.

The walk comes from the simulator's pure code (`sim.trajectory.generate_walk`); the bag gets the node's sensor
rates, seeded noise and stamps, and the ground-truth CoP and CoM topics - without DDS, so that the analysis
benchmark and `tests/test_sim_analysis.py` can use a realistic recording.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from sim.fall import FallDecision
from sim.footsteps import plan_walk_steps, standing_stance
from sim.model import load_sim_model
from sim.params import params_from_config
from sim.stream import take
from sim.trajectory import generate_walk
from testkit.ground_truth import COM_TOPIC, COP_TOPIC

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def _header(ns, frame):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)


def _vec(v):
    return T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _point(v):
    return T["geometry_msgs/msg/Point"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def write_sim_bag(path: Path, loaded, nsteps: int, ratio: float = 0.20, step_time: float = 1.0) -> float:
    """Generate a sim walk of `nsteps` and record it like `sim.node` publishes it (noise included); returns its duration."""
    return record_sim_trial(path, loaded, nsteps, ratio, step_time).duration


def record_sim_trial(path: Path, loaded, nsteps: int, ratio: float = 0.20, step_time: float = 1.0,
                     fall_step: int | None = None, outcome: str | None = "success", seed: int | None = None):
    """`write_sim_bag` returning the simulated `Trial` (its `fall_start` is the ground truth of a fall).

    `fall_step` makes the walk tip over in mid-swing of that step (0-based), as `sim.fall` does; `outcome`
    None leaves the bag without a stated outcome; `seed` overrides the config's noise seed.
    """
    sm = load_sim_model(loaded.model_path)
    params = params_from_config(loaded)
    stance = standing_stance(0.0, params.step_width)
    steps = plan_walk_steps(stance, nsteps, ratio * loaded.config.leg_length)
    fall = None if fall_step is None else FallDecision(True, fall_step, 1.0)
    trial = generate_walk(sm, params, stance, steps, step_time, fall)
    rng = np.random.default_rng(params.seed if seed is None else seed)
    epoch = 1_700_000_000 * 10**9
    n = len(trial)
    topics = params.topics
    msgs = []

    def stamps(idx):
        return epoch + np.round(idx * 1e9 / params.base_rate).astype(np.int64)

    idx = np.arange(0, n, params.decimation(params.rate_joint_states))
    s = take(trial, idx, idx, params.noise, rng)
    for k, ns in enumerate(stamps(idx)):
        ns = int(ns)
        msgs.append((ns, topics.joint_states, "sensor_msgs/msg/JointState", T["sensor_msgs/msg/JointState"](
            header=_header(ns, ""), name=list(sm.joint_names), position=s.joint_pos[k], velocity=s.joint_vel[k],
            effort=np.zeros(0))))
        msgs.append((ns, COM_TOPIC, "geometry_msgs/msg/PointStamped",
                     T["geometry_msgs/msg/PointStamped"](header=_header(ns, "world"), point=_point(s.com[k]))))
    idx = np.arange(0, n, params.decimation(params.rate_wrench))
    s = take(trial, idx, idx, params.noise, rng)
    for k, ns in enumerate(stamps(idx)):
        ns = int(ns)
        for j, (topic, frame) in enumerate(((topics.left_wrench, topics.left_sensor_frame),
                                            (topics.right_wrench, topics.right_sensor_frame))):
            w = s.wrench[j, k]
            msgs.append((ns, topic, "geometry_msgs/msg/WrenchStamped", T["geometry_msgs/msg/WrenchStamped"](
                header=_header(ns, frame), wrench=T["geometry_msgs/msg/Wrench"](force=_vec(w[:3]), torque=_vec(w[3:])))))
        msgs.append((ns, COP_TOPIC, "geometry_msgs/msg/PointStamped",
                     T["geometry_msgs/msg/PointStamped"](header=_header(ns, "world"), point=_point(np.nan_to_num(s.cop[k], nan=0.0)))))
    idx = np.arange(0, n, params.decimation(params.rate_imu))
    s = take(trial, idx, idx, params.noise, rng)
    for k, ns in enumerate(stamps(idx)):
        ns = int(ns)
        q = s.imu_quat[k]
        msgs.append((ns, topics.imu, "sensor_msgs/msg/Imu", T["sensor_msgs/msg/Imu"](
            header=_header(ns, topics.imu_frame), orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
            orientation_covariance=np.zeros(9), angular_velocity=_vec(s.imu_gyro[k]), angular_velocity_covariance=np.zeros(9),
            linear_acceleration=_vec(s.imu_acc[k]), linear_acceleration_covariance=np.zeros(9))))
    msgs.sort(key=lambda m: m[0])
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as writer:
        writer.set_custom_data("ratio", str(ratio))
        if outcome is not None:
            writer.set_custom_data("outcome", outcome)
        conns = {}
        for _, topic, msgtype, _ in msgs:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=STORE)
        for ns, topic, msgtype, msg in msgs:
            writer.write(conns[topic], ns, STORE.serialize_cdr(msg, msgtype))
    return trial
