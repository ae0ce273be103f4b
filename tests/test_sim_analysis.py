"""Analysis of a simulated-robot recording against the simulator's ground truth (issue 6 acceptance).

The walk is precomputed by the simulator's own pure code (`sim.trajectory.generate_walk`) and written into an
MCAP bag the way `sim.node` publishes it (sensor rates, noise, stamps, ground-truth topics) - no DDS needed.
Checks: CoP from the wrenches within 5 mm of `/sim/ground_truth/cop` (95th percentile), CoM within 5 mm of
`/sim/ground_truth/com`, one detected touch-down per commanded step.
"""

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from analysis.events import detect_contacts
from analysis.ground_truth import COM_TOPIC, COP_TOPIC, horizontal_error, truth_on
from analysis.indicators import IndicatorConfig, compute_indicators
from analysis.pipeline import load_model, wrench_convention
from analysis.preprocess import preprocess
from analysis.sources.bag import BagTopics, read_bag
from robot_config import load_robot_config

sim_trajectory = pytest.importorskip("sim.trajectory")
from sim.footsteps import plan_walk_steps, standing_stance  # noqa: E402
from sim.model import load_sim_model  # noqa: E402
from sim.params import params_from_config  # noqa: E402
from sim.stream import take  # noqa: E402

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
NSTEPS = 6


def _header(ns, frame):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)


def _vec(v):
    return T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _point(v):
    return T["geometry_msgs/msg/Point"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def write_sim_bag(path: Path, loaded, ratio: float = 0.20) -> None:
    """Generate a sim walk of NSTEPS and record it like `sim.node` publishes it (noise included)."""
    sm = load_sim_model(loaded.model_path)
    params = params_from_config(loaded)
    stance = standing_stance(0.0, params.step_width)
    steps = plan_walk_steps(stance, NSTEPS, ratio * loaded.config.leg_length)
    trial = sim_trajectory.generate_walk(sm, params, stance, steps, 1.0)
    rng = np.random.default_rng(params.seed)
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
        writer.set_custom_data("outcome", "success")
        conns = {}
        for _, topic, msgtype, _ in msgs:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=STORE)
        for ns, topic, msgtype, msg in msgs:
            writer.write(conns[topic], ns, STORE.serialize_cdr(msg, msgtype))


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    loaded = load_robot_config("sim-reemc")
    bag = tmp_path_factory.mktemp("sim") / "trial"
    write_sim_bag(bag, loaded)
    model = load_model(loaded)
    topics = BagTopics.from_config(loaded.config)
    trial = read_bag(bag, topics, model.joint_names, rate=200.0)
    ev = detect_contacts(trial.t, trial.left.force[:, 2], trial.right.force[:, 2])
    full = preprocess(model, trial, ev.left, ev.right, torques=False)
    cfg = IndicatorConfig(leg_length=loaded.config.leg_length, norm_mass=loaded.config.mass,
                          wrench=wrench_convention(loaded, model, csv=False))
    return trial, ev, compute_indicators(model, full, ev.left, ev.right, cfg)


def test_cop_within_5_mm_of_ground_truth(analysed):
    trial, ev, ind = analysed
    err = horizontal_error(ind.cop, truth_on(trial, COP_TOPIC, trial.t), ev.left | ev.right)
    assert err < 0.005, f"CoP 95th percentile error {err * 1000:.2f} mm"


def test_com_within_5_mm_of_ground_truth(analysed):
    trial, ev, ind = analysed
    err = horizontal_error(ind.com, truth_on(trial, COM_TOPIC, trial.t))
    assert err < 0.005, f"CoM 95th percentile error {err * 1000:.2f} mm"


def test_touchdowns_match_commanded_steps(analysed):
    _, ev, _ = analysed
    assert ev.left_events.td_index.size + ev.right_events.td_index.size == NSTEPS
