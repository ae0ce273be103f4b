"""A synthetic walking recording with analytically known contacts and CoP, written as a real bag.

Used by tests and benchmarks: a small 12-joint biped (URDF generated here), standing still on both soles while
the vertical load moves between the feet on a step schedule (DS, right swing, DS, left swing, ...). Each
foot's CoP travels linearly from 5 cm behind to 5 cm ahead of its sole centre during its contact; the wrench
is measured by a sensor `sensor_height` above the sole centre, axes aligned with the (flat, unrotated) sole.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore

LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
AXES = ("0 0 1", "1 0 0", "0 1 0", "0 1 0", "0 1 0", "1 0 0")
THIGH = SHANK = 0.35
ANKLE_HEIGHT = 0.06
HIP_WIDTH = 0.09


def joint_names() -> tuple[str, ...]:
    """The biped's joints in URDF (= Pinocchio) order."""
    return tuple(f"{side}_{j}" for side in ("left", "right") for j in LEG_JOINTS)


def biped_urdf() -> str:
    """URDF text of the synthetic biped: a 30 kg trunk and two 6-DoF legs ending in `<side>_sole_link` frames."""

    def link(name, mass, com, inertia=0.02):
        return (f'<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{mass}"/>'
                f'<inertia ixx="{inertia}" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/></inertial></link>')

    parts = ['<?xml version="1.0"?>', '<robot name="synthetic_biped">', link("base_link", 30.0, "0 0 0.2", 0.8)]
    for side, sign in (("left", 1), ("right", -1)):
        parent = "base_link"
        offsets = (f"0 {sign * HIP_WIDTH} 0", "0 0 0", "0 0 0", f"0 0 {-THIGH}", f"0 0 {-SHANK}", "0 0 0")
        masses = (0.5, 0.5, 5.0, 3.0, 0.5, 1.5)
        coms = ("0 0 0", "0 0 0", f"0 0 {-THIGH / 2}", f"0 0 {-SHANK / 2}", "0 0 0", f"0.02 0 {-ANKLE_HEIGHT / 2}")
        for j, axis, off, mass, com in zip(LEG_JOINTS, AXES, offsets, masses, coms, strict=True):
            child = f"{side}_{j}_link" if j != "ankle_roll" else f"{side}_foot"
            parts.append(link(child, mass, com))
            parts.append(f'<joint name="{side}_{j}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                         f'<origin xyz="{off}"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="200" velocity="10"/></joint>')
            parent = child
        parts.append(f'<link name="{side}_sole_link"/>')
        parts.append(f'<joint name="{side}_sole_joint" type="fixed"><parent link="{side}_foot"/><child link="{side}_sole_link"/>'
                     f'<origin xyz="0 0 {-ANKLE_HEIGHT}"/></joint>')
    parts.append("</robot>")
    return "\n".join(parts)


def write_biped(folder: Path) -> Path:
    """Write the URDF into `folder` and return its path."""
    path = Path(folder) / "synthetic_biped.urdf"
    path.write_text(biped_urdf())
    return path


@dataclass(frozen=True)
class Schedule:
    """Contact intervals per foot (seconds), and the step parameters that produced them."""

    left: tuple[tuple[float, float], ...]
    right: tuple[tuple[float, float], ...]
    duration: float
    single: float
    double: float


def schedule(duration: float = 25.0, single: float = 0.7, double: float = 0.3, settle: float = 1.5) -> Schedule:
    """Both feet down for `settle` s, then alternate right swing / left swing with DS between, both down at the end."""
    left, right = [[0.0, None]], [[0.0, None]]
    t = settle
    swing_right = True
    while t + single + double + settle <= duration:
        foot = right if swing_right else left
        foot[-1][1] = t  # toe-off
        foot.append([t + single, None])  # touch-down
        t += single + double
        swing_right = not swing_right
    left[-1][1] = right[-1][1] = duration
    return Schedule(tuple(map(tuple, left)), tuple(map(tuple, right)), duration, single, double)


def vertical_loads(sched: Schedule, t: np.ndarray, weight: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-foot F_z: split evenly while settling, all on the stance foot in SS, a linear hand-over from the
    trailing to the leading foot during each DS (to an even split in the final DS, where both stay down)."""

    def down(intervals):
        m = np.zeros(t.shape, dtype=bool)
        for a, b in intervals:
            m |= (t >= a) & (t < b)
        return m

    l_down, r_down = down(sched.left), down(sched.right)
    share_left = np.where(l_down & ~r_down, 1.0, 0.0)
    tds = sorted([(a, "l") for a, _ in sched.left[1:]] + [(a, "r") for a, _ in sched.right[1:]])
    both = l_down & r_down
    share_left[both] = 0.5
    for k, (a, foot) in enumerate(tds):
        m = both & (t >= a) & (t < a + sched.double + 1e-12) if k < len(tds) - 1 else both & (t >= a)
        progress = np.clip((t[m] - a) / sched.double, 0.0, 1.0) * (0.5 if k == len(tds) - 1 else 1.0)
        share_left[m] = progress if foot == "l" else 1.0 - progress
    return weight * share_left * l_down, weight * (1.0 - share_left) * r_down


def cop_offsets(intervals, t: np.ndarray, reach: float = 0.05) -> np.ndarray:
    """Per-sample CoP x offset (m) from the sole centre: linear from -reach to +reach over each contact."""
    x = np.zeros(t.shape)
    for a, b in intervals:
        m = (t >= a) & (t < b)
        x[m] = -reach + 2 * reach * (t[m] - a) / max(b - a, 1e-9)
    return x


@dataclass(frozen=True)
class SyntheticTrial:
    """The signals written into the bag, at their own rates, with the analytic truth."""

    sched: Schedule
    weight: float
    sensor_height: float
    stance_q: np.ndarray  # joint angles (constant)
    base_height: float
    sole_y: tuple[float, float]


def standing_pose() -> tuple[np.ndarray, float]:
    """Joint angles of a slightly crouched stance (hip -0.2, knee 0.4, ankle -0.2) and the base height it gives."""
    leg = np.array([0.0, 0.0, -0.2, 0.4, -0.2, 0.0])
    height = (THIGH + SHANK) * np.cos(0.2) + ANKLE_HEIGHT
    return np.concatenate([leg, leg]), float(height)


def write_bag(path: Path, duration: float = 25.0, storage: str = "mcap", rates=(500.0, 1000.0, 500.0),
              mass: float = 52.0, sensor_height: float = 0.04, custom: dict[str, str] | None = None,
              topics=("/joint_states", "/left_ankle_ft", "/right_ankle_ft", "/base_imu"),
              mutate=None, extras: bool = False, compress: bool = False,
              events: Sequence[tuple[float, dict]] | None = None, receive=None) -> SyntheticTrial:
    """Write a synthetic trial as a rosbag2 (`storage` "mcap"/"sqlite3") or ROS 1 (`storage` "ros1") bag.

    `extras` adds a base odometry `/odom` (200 Hz), the ground-truth CoP `/sim/ground_truth/cop`
    (geometry_msgs/PointStamped, 100 Hz, world frame with the base over the origin) and one `/i3sa/events` String.
    `compress` writes zstd-compressed MCAP chunks (sqlite3: per-message compression). `events` are
    (time s, JSON payload) annotations on `/i3sa/events`, as the conductor writes them (in ROS 1 bags too).

    `mutate(topic, stamps_ns, rows)` may edit the per-topic header stamps / values before writing (malformed
    fixtures); messages keep their original log times. `receive(topic, log_ns)` may then change the log times
    (the receive times a late conductor writes), e.g. delay one topic's.
    """
    sched = schedule(duration)
    weight = mass * 9.81
    q_joints, height = standing_pose()
    js_rate, ft_rate, imu_rate = rates
    ros1 = storage == "ros1"
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_JAZZY)
    T = store.types
    t_start_ns = 1_700_000_000 * 10**9

    def stamp(ns):
        return T["builtin_interfaces/msg/Time"](sec=int(ns // 10**9), nanosec=int(ns % 10**9))

    def header(ns, frame):
        if ros1:
            return T["std_msgs/msg/Header"](seq=0, stamp=stamp(ns), frame_id=frame)
        return T["std_msgs/msg/Header"](stamp=stamp(ns), frame_id=frame)

    series = {}
    t_js = np.arange(0, duration, 1 / js_rate)
    series[topics[0]] = (t_js, np.tile(q_joints, (t_js.size, 1)))
    t_ft = np.arange(0, duration, 1 / ft_rate)
    fl, fr = vertical_loads(sched, t_ft, weight)
    for name, fz, intervals in ((topics[1], fl, sched.left), (topics[2], fr, sched.right)):
        cx = cop_offsets(intervals, t_ft)
        # point load (0, 0, fz) at (cx, 0, 0) seen from a sensor at (0, 0, h): m = (c - p_s) x f
        rows = np.column_stack([0 * fz, 0 * fz, fz, 0 * fz, -cx * fz, 0 * fz])
        series[name] = (t_ft, rows)
    t_imu = np.arange(0, duration, 1 / imu_rate)
    series[topics[3]] = (t_imu, np.tile([0, 0, 0, 1.0, 0, 0, 0, 0, 0, 9.81], (t_imu.size, 1)))
    if extras:
        t_odom = np.arange(0, duration, 1 / 200.0)
        series["/odom"] = (t_odom, np.tile([0, 0, height, 0, 0, 0, 1.0], (t_odom.size, 1)))
        t_gt = np.arange(0, duration, 1 / 100.0)
        fl_gt, fr_gt = vertical_loads(sched, t_gt, weight)
        cx = (fl_gt * cop_offsets(sched.left, t_gt) + fr_gt * cop_offsets(sched.right, t_gt)) / (fl_gt + fr_gt)
        cy = (fl_gt - fr_gt) * HIP_WIDTH / (fl_gt + fr_gt)
        series["/sim/ground_truth/cop"] = (t_gt, np.column_stack([cx, cy, 0 * cx]))
    texts = ['{"kind": "command_sent"}'] if extras else []
    if events:
        texts += [json.dumps(payload) for _, payload in events]
    if texts:
        times = ([0.5] if extras else []) + [float(at) for at, _ in events or ()]
        series["/i3sa/events"] = (np.array(times), np.arange(len(texts), dtype=float)[:, None])
    stamps = {name: np.round(ts * 1e9).astype(np.int64) + t_start_ns for name, (ts, _) in series.items()}
    rows = {name: r for name, (_, r) in series.items()}
    log_stamps = dict(stamps)
    if mutate is not None:
        for name in list(rows):
            stamps[name], rows[name] = mutate(name, stamps[name], rows[name])
            if len(stamps[name]) != len(log_stamps[name]):  # messages dropped or added: log at the new stamps
                log_stamps[name] = stamps[name]
    if receive is not None:
        log_stamps = {name: np.asarray(receive(name, ns), dtype=np.int64) for name, ns in log_stamps.items()}
    names = list(joint_names())

    def message(name, ns, row):
        if name == topics[0]:
            return T["sensor_msgs/msg/JointState"](header=header(ns, ""), name=names, position=np.asarray(row, float),
                                                   velocity=np.zeros(len(names)), effort=np.array([], float))
        if name in topics[1:3]:
            W, V = T["geometry_msgs/msg/Wrench"], T["geometry_msgs/msg/Vector3"]
            return T["geometry_msgs/msg/WrenchStamped"](header=header(ns, name.strip("/") + "_link"),
                                                        wrench=W(force=V(x=row[0], y=row[1], z=row[2]),
                                                                 torque=V(x=row[3], y=row[4], z=row[5])))
        V, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
        if name == "/odom":
            P = T["geometry_msgs/msg/Point"]
            pose = T["geometry_msgs/msg/Pose"](position=P(x=row[0], y=row[1], z=row[2]),
                                               orientation=Q(x=row[3], y=row[4], z=row[5], w=row[6]))
            twist = T["geometry_msgs/msg/Twist"](linear=V(x=0.0, y=0.0, z=0.0), angular=V(x=0.0, y=0.0, z=0.0))
            return T["nav_msgs/msg/Odometry"](header=header(ns, "odom"), child_frame_id="base_link",
                                              pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                                              twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)))
        if name == "/sim/ground_truth/cop":
            return T["geometry_msgs/msg/PointStamped"](header=header(ns, "world"),
                                                       point=T["geometry_msgs/msg/Point"](x=row[0], y=row[1], z=row[2]))
        if name == "/i3sa/events":
            return T["std_msgs/msg/String"](data=texts[int(row[0])])
        return T["sensor_msgs/msg/Imu"](header=header(ns, "base_link"), orientation=Q(x=row[0], y=row[1], z=row[2], w=row[3]),
                                        orientation_covariance=np.zeros(9), angular_velocity=V(x=row[4], y=row[5], z=row[6]),
                                        angular_velocity_covariance=np.zeros(9),
                                        linear_acceleration=V(x=row[7], y=row[8], z=row[9]),
                                        linear_acceleration_covariance=np.zeros(9))

    types = {topics[0]: "sensor_msgs/msg/JointState", topics[1]: "geometry_msgs/msg/WrenchStamped",
             topics[2]: "geometry_msgs/msg/WrenchStamped", topics[3]: "sensor_msgs/msg/Imu",
             "/odom": "nav_msgs/msg/Odometry", "/sim/ground_truth/cop": "geometry_msgs/msg/PointStamped",
             "/i3sa/events": "std_msgs/msg/String"}
    order = sorted(((int(ns), name, k) for name in rows for k, ns in enumerate(log_stamps[name])), key=lambda x: x[0])
    if ros1:
        from rosbags.rosbag1 import Writer as Writer1

        writer = Writer1(path)
        writer.open()
        conns = {name: writer.add_connection(name, types[name], typestore=store) for name in rows}
        serialize = store.serialize_ros1
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(path, version=Writer.VERSION_LATEST, storage_plugin=plugin)
        if compress:
            from rosbags.rosbag2 import CompressionFormat, CompressionMode

            writer.set_compression(CompressionMode.STORAGE if storage == "mcap" else CompressionMode.MESSAGE,
                                   CompressionFormat.ZSTD)
        for key, value in (custom or {}).items():
            writer.set_custom_data(key, value)
        writer.open()
        conns = {name: writer.add_connection(name, types[name], typestore=store) for name in rows}
        serialize = store.serialize_cdr
    for ns, name, k in order:
        msg = message(name, int(stamps[name][k]), rows[name][k])
        writer.write(conns[name], ns, serialize(msg, types[name]))
    writer.close()
    return SyntheticTrial(sched, weight, sensor_height, q_joints, height, (HIP_WIDTH, -HIP_WIDTH))


SOLE_POLYGON = ((-0.09, -0.07), (0.12, -0.07), (0.12, 0.07), (-0.09, 0.07))


def load_biped(folder: Path):
    """The synthetic biped as a `RobotModel` (URDF written into `folder`, soles 0.21 x 0.14 m)."""
    from analysis.model import SoleFrame, load_robot_model

    path = write_biped(folder)
    return load_robot_model(path, SoleFrame("left_sole_link", SOLE_POLYGON), SoleFrame("right_sole_link", SOLE_POLYGON))


def write_config(folder: Path, name: str = "synthetic-biped") -> Path:
    """A robot config YAML for the synthetic biped (URDF beside it); the wrench sensors sit 4 cm above the soles."""
    folder = Path(folder)
    write_biped(folder)
    poly = [list(p) for p in SOLE_POLYGON]
    path = folder / f"{name}.yaml"
    path.write_text(
        f"name: {name}\n"
        "description: synthetic biped of the analysis tests\n"
        "model: {file: synthetic_biped.urdf}\n"
        f"leg_length: {THIGH + SHANK + ANKLE_HEIGHT}\n"
        "mass: 52.0\n"
        f"sole: {{left: {poly}, right: {poly}}}\n"
        "topics:\n"
        "  joint_states: {name: /joint_states}\n"
        "  left_wrench: {name: /left_ankle_ft, sensor_frame: left_ft_sensor, sole_offset: [0.0, 0.0, 0.04]}\n"
        "  right_wrench: {name: /right_ankle_ft, sensor_frame: right_ft_sensor, sole_offset: [0.0, 0.0, 0.04]}\n"
        "  imu: {name: /base_imu, frame: base_link}\n"
        "controller: {kind: manual}\n"
        "step_times: {0.20: 1.0}\n"
    )
    return path
