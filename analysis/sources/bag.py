"""Reader for robot recordings: rosbag2 directories (MCAP or sqlite3), bare .mcap/.db3 files and ROS 1 bags.

Opened through `rosbags.highlevel.AnyReader` (Jazzy typestore for bags without definitions); the message bytes
of MCAP storage come from `mcap_records` (a faster scan of the same file), and fixed-layout messages are decoded
in bulk by `cdr_arrays`. The topics are named by the robot config (`BagTopics.from_config`): joint states,
left/right foot wrenches, the base IMU, an optional base odometry, extras. Each message is timed by its `header.stamp` (the bag's receive time only when the
stamp is zero, i.e. never set). Every stream is resampled onto one time base - the left wrench stream's stamps
within the span all required streams cover, or a uniform `rate` - by linear interpolation, quaternions by slerp.
The bag's custom data (session, robot, level, ratio, attempt, step parameters, outcome) goes into `meta`, and so
do String topics (JSON `[[t, text], ...]` under the topic name), the conductor's `/i3sa/events` always. Where
the conductor's own annotations inside the bag (`recording_started` repeats the custom data, `outcome`)
disagree with an edited metadata.yaml, the annotation wins and a warning says so. The streams must belong
together, judged on their header stamps alone (`analysis.recording_checks.bag_span`): a topic that starts late
or ends early trims the trial to the span all topics cover, with a warning, and one out of step (shifted, another
clock, in milliseconds, or more than 3 s short) is refused naming the topic. The receive times only give the
conductor's lag, a note (`TrialData.notes`); gaps become `TrialData.gaps` and warnings.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation, Slerp

from analysis.base_coordinates import continuous_quaternions
from analysis.outcomes import EVENTS_TOPIC
from analysis.recording_checks import StreamTimes, bag_span, find_gaps, gap_warnings, lag_notes
from analysis.sources import cdr_arrays as cdr
from analysis.sources import mcap_records
from analysis.sources.errors import SourceError
from analysis.trial_data import Imu, TrialData, Wrench
from i3sa_records.event_kinds import EventKind
from i3sa_records.events import message_events

if TYPE_CHECKING:
    from robot_config.schema import RobotConfig

JOINT_STATE = "sensor_msgs/msg/JointState"
WRENCH = "geometry_msgs/msg/WrenchStamped"
IMU = "sensor_msgs/msg/Imu"
ODOMETRY = "nav_msgs/msg/Odometry"
STRING = "std_msgs/msg/String"
POINT_TYPES = {"geometry_msgs/msg/PointStamped": "point", "geometry_msgs/msg/Vector3Stamped": "vector"}
ANNOTATIONS = EVENTS_TOPIC

Message = Any
"""A message deserialised by rosbags: its class is built at run time from the bag's definitions (no static type)."""


@dataclass(frozen=True)
class BagTopics:
    """Topic names the reader looks for; `imu`/`odometry` may be absent (None), `extras` are read when present."""

    joint_states: str = "/joint_states"
    left_wrench: str = "/left_ankle_ft"
    right_wrench: str = "/right_ankle_ft"
    imu: str | None = "/base_imu"
    odometry: str | None = None
    extras: tuple[str, ...] = ()
    imu_required: bool = False
    events: str | None = EVENTS_TOPIC  # the conductor's annotations (std_msgs/String JSON), read when present

    @classmethod
    def from_config(cls, config: RobotConfig, extras: bool = True) -> BagTopics:
        """The topics of a `robot_config.RobotConfig` (`extras=False` skips its extra topics)."""
        topics = config.topics
        return cls(
            joint_states=topics.joint_states.name,
            left_wrench=topics.left_wrench.name,
            right_wrench=topics.right_wrench.name,
            imu=topics.imu.name,
            odometry=topics.odometry.name if topics.odometry else None,
            extras=tuple(t.name for t in topics.extra) if extras else (),
            imu_required=False,
        )


@dataclass(frozen=True)
class Stream:
    """One topic's decoded samples: stamps (ns), named (n, k) value blocks, and the bag's receive times (ns)."""

    topic: str
    stamps: np.ndarray
    values: dict[str, np.ndarray]
    received: np.ndarray | None = None


def _stamp(msg: Message, log_time: int) -> int:
    header = getattr(msg, "header", None)
    if header is None:
        return log_time
    ns = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
    return ns if ns > 0 else log_time


def _vec3(v: Message) -> list[float]:
    return [v.x, v.y, v.z]


def _quat(q: Message) -> list[float]:
    return [q.x, q.y, q.z, q.w]


def _decode_wrench(msgs: Sequence[Message]) -> cdr.Blocks:
    return {
        "force": np.array([_vec3(m.wrench.force) for m in msgs], dtype=float).reshape(-1, 3),
        "torque": np.array([_vec3(m.wrench.torque) for m in msgs], dtype=float).reshape(-1, 3),
    }


def _decode_imu(msgs: Sequence[Message]) -> cdr.Blocks:
    return {
        "orientation": np.array([_quat(m.orientation) for m in msgs], dtype=float).reshape(-1, 4),
        "angular_velocity": np.array([_vec3(m.angular_velocity) for m in msgs], dtype=float).reshape(-1, 3),
        "linear_acceleration": np.array([_vec3(m.linear_acceleration) for m in msgs], dtype=float).reshape(-1, 3),
    }


def _decode_odometry(msgs: Sequence[Message]) -> cdr.Blocks:
    return {
        "position": np.array([_vec3(m.pose.pose.position) for m in msgs], dtype=float).reshape(-1, 3),
        "orientation": np.array([_quat(m.pose.pose.orientation) for m in msgs], dtype=float).reshape(-1, 4),
        "linear": np.array([_vec3(m.twist.twist.linear) for m in msgs], dtype=float).reshape(-1, 3),
        "angular": np.array([_vec3(m.twist.twist.angular) for m in msgs], dtype=float).reshape(-1, 3),
    }


def _decode_generic(msgs: Sequence[Message]) -> cdr.Blocks:
    """Numeric content of a common extra type (points, vectors, poses, odometry, scalars)."""
    first = msgs[0]
    if hasattr(first, "point"):
        return {"point": np.array([_vec3(m.point) for m in msgs], dtype=float)}
    if hasattr(first, "vector"):
        return {"vector": np.array([_vec3(m.vector) for m in msgs], dtype=float)}
    if hasattr(first, "twist") and hasattr(first, "pose"):
        return _decode_odometry(msgs)
    if hasattr(first, "pose"):
        return {"position": np.array([_vec3(m.pose.position) for m in msgs], dtype=float),
                "orientation": np.array([_quat(m.pose.orientation) for m in msgs], dtype=float)}
    if isinstance(getattr(first, "data", None), (int, float)):
        return {"data": np.array([[m.data] for m in msgs], dtype=float)}
    return {}


def _decode_joint_states(topic: str, msgs: Sequence[Message],
                         joint_names: Sequence[str] | None) -> tuple[tuple[str, ...], cdr.Blocks]:
    """Positions (and velocities/efforts when every message has them) in `joint_names` order."""
    first_names = tuple(msgs[0].name)
    names = tuple(joint_names) if joint_names is not None else first_names
    missing = [j for j in names if j not in first_names]
    if missing:
        raise SourceError(topic, f"joint states lack joint(s) {', '.join(missing[:5])}" + (" ..." if len(missing) > 5 else ""))
    order = np.array([first_names.index(j) for j in names], dtype=int)
    n, nj = len(msgs), len(first_names)
    blocks = {key: np.full((n, len(names)), np.nan) for key in ("position", "velocity", "effort")}
    has = {"position": True, "velocity": True, "effort": True}
    for k, m in enumerate(msgs):
        idx = order
        if tuple(m.name) != first_names:
            current = list(m.name)
            try:
                idx = np.array([current.index(j) for j in names], dtype=int)
            except ValueError as exc:
                raise SourceError(topic, f"message {k} lacks a joint: {exc}") from None
            nj_k = len(current)
        else:
            nj_k = nj
        for key in blocks:
            arr = np.asarray(getattr(m, key), dtype=float)
            if arr.shape[0] == nj_k:
                blocks[key][k] = arr[idx]
            elif key == "position":
                raise SourceError(topic, f"message {k} has {arr.shape[0]} positions for {nj_k} names")
            else:
                has[key] = False
    out = {"position": blocks["position"]}
    for key in ("velocity", "effort"):
        block = blocks[key]
        if has[key] and not np.all(np.isnan(block)):
            out[key] = block
    return names, out


def _check_stream(stream: Stream, where: str) -> None:
    """Stamps strictly increasing, values finite."""
    steps = np.diff(stream.stamps)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        kind = "duplicate" if steps[k] == 0 else "non-monotonic"
        raise SourceError(f"{where} topic {stream.topic}", f"{kind} header.stamp at message {k + 1} "
                          f"({stream.stamps[k + 1]} ns after {stream.stamps[k]} ns)")
    for key, block in stream.values.items():
        bad = np.argwhere(~np.isfinite(block))
        if bad.size:
            raise SourceError(f"{where} topic {stream.topic}", f"non-finite {key} at message {bad[0][0]}")


@dataclass(frozen=True)
class BagContents:
    """What `read_streams` decoded: sensor streams by role, joint names, custom data, extra and String topics,
    and the texts of the conductor's annotations (`/i3sa/events`) in the bag."""

    streams: dict[str, Stream]
    joint_names: tuple[str, ...]
    custom: dict[str, str]
    extras: dict[str, Stream]
    strings: dict[str, list[tuple[int, str]]]
    annotations: tuple[str, ...] = ()
    recorded_joints: tuple[str, ...] = ()  # the joint names the joint states carry (the model's or not)


def _roles(topics: BagTopics) -> tuple[dict[str, tuple[str, str]], dict[str, tuple[str, str]]]:
    """(required, optional) role -> (topic, message type)."""
    required = {"joint_states": (topics.joint_states, JOINT_STATE), "left": (topics.left_wrench, WRENCH),
                "right": (topics.right_wrench, WRENCH)}
    optional: dict[str, tuple[str, str]] = {}
    if topics.imu:
        (required if topics.imu_required else optional)["imu"] = (topics.imu, IMU)
    if topics.odometry:
        optional["odometry"] = (topics.odometry, ODOMETRY)
    return required, optional


def _open(path: Path) -> AnyReader:
    if not path.exists():
        raise SourceError(path, "no such file or directory")
    try:
        reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as exc:  # rosbags raises reader-specific errors (and struct/OS errors on damaged files)
        raise SourceError(path, f"cannot open bag ({exc}); truncated or not a rosbag?") from exc
    return reader


def _custom_data(reader: AnyReader) -> dict[str, str]:
    """The rosbag2 metadata's custom_data (none for ROS 1 bags)."""
    custom = {}
    for sub in reader.readers:
        extra = getattr(getattr(getattr(sub, "storage", None), "metadata", None), "custom", None)
        if isinstance(extra, dict):
            custom.update({str(k): str(v) for k, v in extra.items()})
    return custom


def _match_topics(path: Path, reader: AnyReader, required: dict[str, tuple[str, str]],
                  optional: dict[str, tuple[str, str]]) -> tuple[dict[str, str], dict[str, list[Connection]]]:
    """(role -> topic of the roles present, topic -> connections); a missing required topic or a wrong type fails."""
    by_topic: dict[str, list[Connection]] = {}
    for conn in reader.connections:
        by_topic.setdefault(conn.topic, []).append(conn)
    wanted = {}
    for role, (name, msgtype) in {**required, **optional}.items():
        conns = by_topic.get(name)
        if not conns:
            if role in required:
                raise SourceError(path, f"missing topic {name} (bag has: {', '.join(sorted(by_topic)) or 'none'})")
            continue
        if conns[0].msgtype != msgtype:
            raise SourceError(path, f"topic {name} has type {conns[0].msgtype}, expected {msgtype}")
        wanted[role] = name
    return wanted, by_topic


def _raw_messages(path: Path, reader: AnyReader,
                  connections: list[Connection]) -> tuple[dict[str, list[bytes]], dict[str, list[int]]]:
    """(topic -> raw messages, topic -> log times ns) of the given connections, in log-time order."""
    raw: dict[str, list[bytes]] = {}
    log: dict[str, list[int]] = {}
    files = _mcap_files(path, reader)
    try:
        if files:
            for topic, (times, datas) in mcap_records.read_messages(files, {c.topic for c in connections}).items():
                raw[topic], log[topic] = datas, times
        else:
            for conn, log_time, data in reader.messages(connections=connections):
                raw.setdefault(conn.topic, []).append(bytes(data))
                log.setdefault(conn.topic, []).append(log_time)
    except Exception as exc:  # as in _open: any storage-level failure while reading chunks
        raise SourceError(path, f"cannot read messages ({exc}); truncated file?") from exc
    return raw, log


def _objects(path: Path, reader: AnyReader, name: str, msgtype: str, raws: list[bytes]) -> list[Message]:
    try:
        return [reader.deserialize(d, msgtype) for d in raws]
    except AnyReaderError as exc:
        raise SourceError(f"{path} topic {name}", f"cannot deserialise: {exc}") from exc


def _decode_role(path: Path, reader: AnyReader, role: str, name: str, msgtype: str, raws: list[bytes],
                 joint_names: Sequence[str] | None
                 ) -> tuple[np.ndarray, dict[str, np.ndarray], tuple[str, ...], tuple[str, ...]]:
    """(header stamps ns, value blocks, joint names, joint names in the messages) of one role's messages: bulk CDR
    decoding, else per message."""
    where = f"{path} topic {name}"
    if reader.is2 and role == "joint_states":
        joints = cdr.decode_joint_states(raws)
        if joints is not None:
            stamps, file_names, blocks = joints
            names, values = _select_joints(where, file_names, blocks, joint_names)
            return stamps, values, names, tuple(file_names)
    elif reader.is2:
        decoded = _fast_decode(role, raws)
        if decoded is not None:
            return decoded[0], decoded[1], (), ()
    msgs = _objects(path, reader, name, msgtype, raws)
    stamps = np.array([_stamp(m, 0) for m in msgs], dtype=np.int64)
    if role == "joint_states":
        names, values = _decode_joint_states(where, msgs, joint_names)
        return stamps, values, names, tuple(msgs[0].name)
    decoders = {"left": _decode_wrench, "right": _decode_wrench, "imu": _decode_imu, "odometry": _decode_odometry}
    return stamps, decoders[role](msgs), (), ()


def _decode_extra(path: Path, reader: AnyReader, name: str, msgtype: str, raws: list[bytes],
                  log_times: list[int]) -> Stream | list[tuple[int, str]] | None:
    """An extra topic as a numeric `Stream`, a list of (stamp, text) for String topics, or None if not numeric."""
    if reader.is2 and msgtype in POINT_TYPES:
        decoded = cdr.decode_stamped_vector(raws)
        if decoded is not None:
            stamps = np.where(decoded[0] > 0, decoded[0], np.asarray(log_times, dtype=np.int64))
            return Stream(name, stamps, {POINT_TYPES[msgtype]: decoded[1]})
    if msgtype == STRING:
        return _decode_strings(path, reader, name, raws, log_times)
    msgs = _objects(path, reader, name, msgtype, raws)
    msg_stamps = [_stamp(m, t) for m, t in zip(msgs, log_times, strict=True)]
    values = _decode_generic(msgs)
    return Stream(name, np.array(msg_stamps, dtype=np.int64), values) if values else None


def _decode_strings(path: Path, reader: AnyReader, name: str, raws: list[bytes],
                    log_times: list[int]) -> list[tuple[int, str]]:
    """A String topic as (stamp ns, text) items."""
    msgs = _objects(path, reader, name, STRING, raws)
    return [(_stamp(m, t), m.data) for m, t in zip(msgs, log_times, strict=True)]


def read_streams(path: Path, topics: BagTopics, joint_names: Sequence[str] | None = None) -> BagContents:
    """Decode the configured topics of the bag at `path` (checked: present, typed, stamps increasing, finite)."""
    required, optional = _roles(topics)
    reader = _open(path)
    try:
        custom = _custom_data(reader)
        wanted, by_topic = _match_topics(path, reader, required, optional)
        extras = [name for name in dict.fromkeys((*topics.extras, topics.events)) if name and name in by_topic]
        raw, log = _raw_messages(path, reader, [c for n in (*wanted.values(), *extras) for c in by_topic[n]])
        streams: dict[str, Stream] = {}
        names: tuple[str, ...] = ()
        recorded: tuple[str, ...] = ()
        for role, name in wanted.items():
            items = raw.get(name, [])
            if len(items) < 2:
                if role in required:
                    raise SourceError(path, f"topic {name} has {len(items)} message(s), need at least 2")
                continue
            stamps, values, got_names, in_messages = _decode_role(path, reader, role, name, by_topic[name][0].msgtype,
                                                                  items, joint_names)
            names = got_names or names
            recorded = in_messages or recorded
            received = np.asarray(log[name], dtype=np.int64)
            stream = Stream(name, np.where(stamps > 0, stamps, received), values, received)
            _check_stream(stream, str(path))
            streams[role] = stream
        numeric: dict[str, Stream] = {}
        strings: dict[str, list[tuple[int, str]]] = {}
        for name in extras:
            if raw.get(name):
                item = _decode_extra(path, reader, name, by_topic[name][0].msgtype, raw[name], log[name])
                if isinstance(item, Stream):
                    numeric[name] = item
                elif item is not None:
                    strings[name] = item
        annotations = _annotation_texts(path, reader, by_topic, raw, log, strings)
    finally:
        reader.close()
    return BagContents(streams, names, custom, numeric, strings, annotations, recorded)


def _annotation_texts(path: Path, reader: AnyReader, by_topic: dict[str, list[Connection]], raw: dict[str, list[bytes]],
                      log: dict[str, list[int]], strings: dict[str, list[tuple[int, str]]]) -> tuple[str, ...]:
    """The JSON texts on `/i3sa/events` (already decoded when it is a configured extra topic)."""
    if ANNOTATIONS in strings:
        return tuple(text for _, text in strings[ANNOTATIONS])
    if not raw.get(ANNOTATIONS) or by_topic[ANNOTATIONS][0].msgtype != STRING:
        return ()
    item = _decode_extra(path, reader, ANNOTATIONS, STRING, raw[ANNOTATIONS], log[ANNOTATIONS])
    return tuple(text for _, text in item) if isinstance(item, list) else ()


def annotated_meta(custom: dict[str, str], annotations: Sequence[str]) -> tuple[dict[str, str], list[str]]:
    """(custom data where the bag's own annotations win, a warning per key an edited metadata.yaml contradicts).

    `recording_started` repeats the custom data the bag was opened with. Only keys metadata.yaml also has are
    compared (and replaced); the outcome is left to `analysis.outcomes`, which weighs the outcome events.
    """
    stated: dict[str, str] = {}
    for event in message_events(annotations):
        custom_data = event.payload.get("custom_data")
        if event.is_(EventKind.RECORDING_STARTED) and not stated and isinstance(custom_data, dict):
            stated.update({str(k): str(v) for k, v in custom_data.items()})
    meta, warnings = dict(custom), []
    for key, value in stated.items():
        if key in custom and not _same(custom[key], value):
            warnings.append(f"metadata.yaml says {key} = {custom[key]!r} but the bag's own annotation on "
                            f"{ANNOTATIONS} says {value!r}: using {value!r} (metadata.yaml edited after recording?)")
            meta[key] = value
    return meta, warnings


def _same(a: str, b: str) -> bool:
    if a == b:
        return True
    try:
        return float(a) == float(b)
    except ValueError:
        return False


def recording_meta(path: str | Path) -> dict[str, str]:
    """What a bag states about itself without its sensor streams: custom data and `/i3sa/events` (as in `meta`)."""
    path = Path(path)
    reader = _open(path)
    try:
        meta = _custom_data(reader)
        conns = [c for c in reader.connections if c.topic == EVENTS_TOPIC and c.msgtype == STRING]
        if conns:
            raw, log = _raw_messages(path, reader, conns)
            raws, times = raw.get(EVENTS_TOPIC, []), log.get(EVENTS_TOPIC, [])
            items = _decode_strings(path, reader, EVENTS_TOPIC, raws, times)
            meta[EVENTS_TOPIC] = json.dumps([[s * 1e-9, text] for s, text in items])
    finally:
        reader.close()
    return meta


def _mcap_files(path: Path, reader: AnyReader) -> list[Path] | None:
    """The MCAP storage files of a rosbag2 recording whose messages the record scanner can read, else None
    (ROS 1 bags, sqlite3, per-message or whole-file compression go through rosbags)."""
    if not reader.is2 or len(reader.readers) != 1:
        return None
    storage = getattr(reader.readers[0], "storage", None)
    if path.is_file():
        return [path] if path.suffix == ".mcap" else None
    mode = getattr(getattr(storage, "metadata", None), "compression_mode", None)
    if mode not in (None, "", "storage"):
        return None
    files = [getattr(s, "path", None) for s in getattr(storage, "storages", [])]
    paths = [Path(f) for f in files if f is not None]
    if not files or len(paths) != len(files) or any(p.suffix != ".mcap" for p in paths):
        return None
    return paths


def _fast_decode(role: str, raws: list[bytes]) -> tuple[np.ndarray, cdr.Blocks] | None:
    """The vectorised CDR decoding of one sensor role's messages (joint states aside), or None when the layout is
    not fixed."""
    if role in ("left", "right"):
        return cdr.decode_wrench(raws)
    if role == "imu":
        return cdr.decode_imu(raws)
    return cdr.decode_odometry(raws)


def _select_joints(where: str, file_names: tuple[str, ...], blocks: cdr.Blocks,
                   joint_names: Sequence[str] | None) -> tuple[tuple[str, ...], cdr.Blocks]:
    """Columns of the fast-decoded joint blocks in `joint_names` order; velocity/effort only when complete."""
    names = tuple(joint_names) if joint_names is not None else file_names
    missing = [j for j in names if j not in file_names]
    if missing:
        raise SourceError(where, f"joint states lack joint(s) {', '.join(missing[:5])}" + (" ..." if len(missing) > 5 else ""))
    if "position" not in blocks or blocks["position"].shape[1] != len(file_names):
        raise SourceError(where, f"positions do not match the {len(file_names)} joint names")
    order = np.array([file_names.index(j) for j in names], dtype=int)
    out: cdr.Blocks = {}
    for key, block in blocks.items():
        if block.shape[1] == len(file_names):
            out[key] = block[:, order]
    return names, out


def _interp(t: np.ndarray, ts: np.ndarray, block: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, ts, block[:, i]) for i in range(block.shape[1])])


def _slerp(t: np.ndarray, ts: np.ndarray, quat: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(quat, axis=1)
    if np.any(norms < 1e-9):
        raise ValueError("zero quaternion")
    rot = Rotation.from_quat(quat / norms[:, None])
    out = Slerp(ts, rot)(np.clip(t, ts[0], ts[-1])).as_quat()
    return continuous_quaternions(out)


def read_bag(
    path: str | Path,
    topics: BagTopics | None = None,
    joint_names: Sequence[str] | None = None,
    rate: float | None = None,
) -> TrialData:
    """Read a bag into `TrialData` on the left-wrench time base (or a uniform `rate` in Hz)."""
    path = Path(path)
    topics = topics or BagTopics()
    contents = read_streams(path, topics, joint_names)
    streams, names, extras, strings = contents.streams, contents.joint_names, contents.extras, contents.strings
    custom, warnings = annotated_meta(contents.custom, contents.annotations)
    origin = int(streams["joint_states"].stamps[0])
    timed = {role: _times(stream, origin) for role, stream in streams.items()}
    optional = [timed[r].name for r in timed if r not in ("joint_states", "left", "right")]
    checked = bag_span(timed["joint_states"], [timed[r] for r in timed if r != "joint_states"], optional)
    if checked.span is None:
        raise SourceError(path, checked.problem or "the streams do not belong together")
    warnings += checked.warnings
    start, stop = (origin + round(x * 1e9) for x in checked.span)
    if stop <= start:
        raise SourceError(path, "the joint-state and wrench streams do not overlap in time")
    t0 = start
    gap_intervals, gap_notes = gap_warnings({s.topic: find_gaps((s.stamps - t0) * 1e-9) for s in streams.values()})
    warnings += gap_notes
    if rate is None:
        base = streams["left"].stamps
        base = base[(base >= start) & (base <= stop)]
        t = (base - t0) * 1e-9
    else:
        if rate <= 0:
            raise SourceError(path, f"resampling rate must be positive, got {rate}")
        t = np.arange(0.0, (stop - start) * 1e-9 + 1e-12, 1.0 / rate)
    if t.size < 2:
        raise SourceError(path, "fewer than 2 samples in the common time span")

    def rel(stream: Stream) -> np.ndarray:
        return (stream.stamps - t0) * 1e-9

    js = streams["joint_states"]
    ts = rel(js)
    joints = _interp(t, ts, js.values["position"])
    n = t.size
    odom = streams.get("odometry")
    if odom is not None:
        to = rel(odom)
        try:
            base_q = np.hstack([_interp(t, to, odom.values["position"]), _slerp(t, to, odom.values["orientation"])])
        except ValueError as exc:
            raise SourceError(f"{path} topic {odom.topic}", f"bad orientation: {exc}") from None
        base_v = np.hstack([_interp(t, to, odom.values["linear"]), _interp(t, to, odom.values["angular"])])
    else:
        base_q = np.full((n, 7), np.nan)
        base_v = np.full((n, 6), np.nan)
    q = np.hstack([base_q, joints])
    v = np.hstack([base_v, _interp(t, ts, js.values["velocity"])]) if "velocity" in js.values else None
    tau = np.hstack([np.full((n, 6), np.nan), _interp(t, ts, js.values["effort"])]) if "effort" in js.values else None

    def wrench(role: str) -> Wrench:
        s = streams[role]
        tr = rel(s)
        return Wrench(force=_interp(t, tr, s.values["force"]), torque=_interp(t, tr, s.values["torque"]))

    imu = None
    if "imu" in streams:
        s = streams["imu"]
        ti = rel(s)
        try:
            orientation = _slerp(t, ti, s.values["orientation"])
        except ValueError as exc:
            raise SourceError(f"{path} topic {s.topic}", f"bad orientation: {exc}") from None
        imu = Imu(orientation=orientation, angular_velocity=_interp(t, ti, s.values["angular_velocity"]),
                  linear_acceleration=_interp(t, ti, s.values["linear_acceleration"]))
    meta = dict(custom)
    meta.update({"format": "rosbag", "t0_ns": str(t0)})
    for name, items in strings.items():
        meta[name] = json.dumps([[(s - t0) * 1e-9, text] for s, text in items])
    extra_series = {}
    for name, stream in extras.items():
        for key, block in stream.values.items():
            extra_series[f"{name}#{key}" if len(stream.values) > 1 else name] = ((stream.stamps - t0) * 1e-9, block)
    return TrialData(
        source=str(path), t=t, joint_names=names, q=q, v=v, a=None, tau=tau,
        left=wrench("left"), right=wrench("right"), imu=imu, has_base_pose=odom is not None, meta=meta,
        extras=extra_series, gaps=tuple(gap_intervals), warnings=tuple(warnings),
        notes=tuple(lag_notes(list(timed.values()))), recorded_joints=contents.recorded_joints,
    )


def _times(stream: Stream, origin_ns: int) -> StreamTimes:
    """A stream's stamps and receive times in seconds from `origin_ns` (for `analysis.recording_checks`)."""
    received = None if stream.received is None else (stream.received - origin_ns) * 1e-9
    return StreamTimes(stream.topic, (stream.stamps - origin_ns) * 1e-9, received)
