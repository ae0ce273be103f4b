"""The robot config schema (configs/robots/NAME.yaml): one validated description of a robot for every part.

It names the model and its sole frames, the normalisation constants, the sole polygons, the ROS topics to
record, the walking-controller interface, step times per level, protocol overrides, fall detection and, for
simulated robots, the simulator's settings. Unknown keys are refused so that a typo never goes unnoticed.

Checked like a safety document: every number is a finite number (no `true`, no string, no `.inf`/`.nan`) within
the bounds stated by its type below (README "Robot configs" lists them); counts are integers; names are limited
to safe characters; the protocol's schedule is bounded (levels, steps per level) so nothing downstream can hang.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Literal, TypeVar

from pydantic import (
    AfterValidator,
    AllowInfNan,
    BaseModel,
    ConfigDict,
    Field,
    Strict,
    ValidationInfo,
    field_validator,
    model_validator,
)

from robot_config.message_types import is_known_type, normalise_type

Real = Annotated[float, Strict(), AllowInfNan(False)]  # a finite number; an int is fine, a bool or a string is not
Count = Annotated[int, Strict(), Field(ge=1, le=100)]
Flag = Annotated[bool, Strict()]
Coordinate = Annotated[Real, Field(ge=-1.0, le=1.0)]  # m, a point of a foot in its own frame
AxisComponent = Annotated[Real, Field(ge=-1.0, le=1.0)]
Ratio = Annotated[Real, Field(gt=0, le=2.0)]  # step length / leg length
Seconds = Annotated[Real, Field(ge=0.01, le=60.0)]
Rate = Annotated[Real, Field(ge=10.0, le=10_000.0)]  # Hz: slower than 10 Hz no sensor stream is usable
Point2 = tuple[Coordinate, Coordinate]
Point3 = tuple[Coordinate, Coordinate, Coordinate]
Axis = tuple[AxisComponent, AxisComponent, AxisComponent]
MAX_LEVELS = 200
MAX_STEPS = 10_000
MAX_ROS_NAME = 247  # rmw's RMW_TOPIC_MAX_NAME_LENGTH (255 less 8 for the DDS prefixes), for topics and services
MAX_SOLE_CORNERS = 64
MAX_SOLE_REACH = 0.5  # m: every sole corner this close to its sole frame's origin

ROBOT_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
ROS_NAME = re.compile(r"/[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*")
FRAME_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_./-]{0,127}")


def _ros_name(name: str) -> str:
    if not ROS_NAME.fullmatch(name):
        raise ValueError(f"expected an absolute ROS name such as /walking_controller/start (letters, digits, _ "
                         f"and /), got {name!r}")
    return _ros_length(name)


def _ros_length(name: str) -> str:
    if len(name) > MAX_ROS_NAME:
        raise ValueError(f"expected a ROS name of at most {MAX_ROS_NAME} characters (the rmw limit), got "
                         f"{len(name)} characters")
    return name


def _frame_name(name: str) -> str:
    if not FRAME_NAME.fullmatch(name):
        raise ValueError(f"expected a frame name of letters, digits, _ . / - (at most 128), got {name!r}")
    return name


def _axis(vector: tuple[float, float, float]) -> tuple[float, float, float]:
    if math.hypot(*vector) < 1e-6:
        raise ValueError(f"expected a non-zero direction, got {vector}")
    return vector


FrameName = Annotated[str, AfterValidator(_frame_name)]
RosName = Annotated[str, AfterValidator(_ros_name)]
Direction = Annotated[Axis, AfterValidator(_axis)]


class Section(BaseModel):
    """Base of every config section: unknown keys are errors, instances are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class SoleMount(Section):
    """Where the sole frames sit on the foot links, for models that lack them (e.g. RBDL Lua models).

    `point` is the sole centre in the foot-link frame; `up` (the sole normal, into the foot) and `forward` are
    foot-link axes. REEM-C's `leg_*_6_link`: point (0.12, 0, 0), up (-1, 0, 0), forward (0, 0, 1).
    """

    left_foot: FrameName
    right_foot: FrameName
    point: Point3
    up: Direction = (0.0, 0.0, 1.0)
    forward: Direction = (1.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _not_parallel(self) -> SoleMount:
        up, fw = self.up, self.forward
        cross = (up[1] * fw[2] - up[2] * fw[1], up[2] * fw[0] - up[0] * fw[2], up[0] * fw[1] - up[1] * fw[0])
        if math.hypot(*cross) < 1e-6 * math.hypot(*up) * math.hypot(*fw):
            raise ValueError(f"expected `forward` not parallel to `up`, got up {up} and forward {fw}")
        return self


class ModelSpec(Section):
    """The robot's kinematic/dynamic model file and the frames the analysis needs."""

    file: str = Field(min_length=1, max_length=4096, description="URDF or RBDL Lua model, relative to the YAML file")
    base_frame: FrameName = "base_link"
    left_sole_frame: FrameName = "left_sole_link"
    right_sole_frame: FrameName = "right_sole_link"
    sole_mount: SoleMount | None = None

    @field_validator("file")
    @classmethod
    def _path(cls, file: str) -> str:
        if "\x00" in file:
            raise ValueError("expected a file path, got one with a NUL character")
        return file


def _polygon_problem(points: list[Point2]) -> str | None:
    """Why `points` is not a simple convex polygon of 3 or more corners near its sole frame, or None when it is.

    Convex and simple: every turn the same way and the turns adding up to one full turn (a pentagram turns the
    same way at every corner but twice around; a corner that doubles back turns by half a turn).
    """
    if len(points) < 3:
        return f"a polygon of at least 3 corners, got {len(points)}"
    far = max(points, key=lambda p: math.hypot(*p))
    if math.hypot(*far) > MAX_SOLE_REACH:
        return (f"every corner within {MAX_SOLE_REACH} m of the sole frame, got {list(far)} "
                f"({math.hypot(*far):.3f} m away)")
    signs = set()
    turning = 0.0
    n = len(points)
    for i in range(n):
        (ax, ay), (bx, by), (cx, cy) = points[i], points[(i + 1) % n], points[(i + 2) % n]
        cross = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
        dot = (bx - ax) * (cx - bx) + (by - ay) * (cy - by)
        if abs(cross) > 1e-12:
            signs.add(cross > 0)
        turning += math.atan2(cross, dot)
    area2 = sum(points[i][0] * points[(i + 1) % n][1] - points[(i + 1) % n][0] * points[i][1] for i in range(n))
    if not signs:
        return "a polygon with a non-zero area, got collinear corners"
    if abs(abs(turning) - 2 * math.pi) > 1e-6:
        return (f"a simple polygon (its edges do not cross), got one that winds {abs(turning) / (2 * math.pi):.1f} "
                "times around")
    if len(signs) > 1:
        return "a convex polygon with corners in order, got a non-convex one"
    if abs(area2) < 1e-9:
        return "a polygon with a non-zero area, got one of almost none"
    return None


class SoleSpec(Section):
    """Sole polygons (x forward, y left, metres) of each foot in its sole frame."""

    left: list[Point2] = Field(max_length=MAX_SOLE_CORNERS)
    right: list[Point2] = Field(max_length=MAX_SOLE_CORNERS)

    @field_validator("left", "right")
    @classmethod
    def _convex(cls, points: list[Point2]) -> list[Point2]:
        problem = _polygon_problem(points)
        if problem:
            raise ValueError(f"expected {problem}")
        return points


class TopicSpec(Section):
    """One ROS topic to record: its name, its message type and how long it may stay silent."""

    name: str
    type: str
    required: Flag = True
    max_silence: Annotated[Real, Field(ge=0.01, le=10.0)] = Field(
        0.5, description="seconds without a message before the link counts as lost")

    @field_validator("name")
    @classmethod
    def _absolute(cls, name: str) -> str:
        if not ROS_NAME.fullmatch(name):
            raise ValueError(f"expected an absolute ROS topic name such as /joint_states, got {name!r}")
        return _ros_length(name)

    @field_validator("type")
    @classmethod
    def _known(cls, msgtype: str) -> str:
        full = normalise_type(msgtype)
        if not is_known_type(full):
            raise ValueError(
                f"expected a ROS 2 Jazzy message type such as sensor_msgs/msg/Imu, got unknown type {msgtype!r}"
            )
        return full


class JointStatesTopic(TopicSpec):
    """sensor_msgs/msg/JointState with positions (and velocities if available) of the joints."""

    type: str = "sensor_msgs/msg/JointState"

    @model_validator(mode="after")
    def _role_type(self) -> JointStatesTopic:
        return _check_role(self, "sensor_msgs/msg/JointState")


class WrenchTopic(TopicSpec):
    """A foot's geometry_msgs/msg/WrenchStamped, in `sensor_frame`, located at `sole_offset` in the sole frame."""

    type: str = "geometry_msgs/msg/WrenchStamped"
    sensor_frame: FrameName
    sole_offset: Point3 = (0.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _role_type(self) -> WrenchTopic:
        return _check_role(self, "geometry_msgs/msg/WrenchStamped")


class ImuTopic(TopicSpec):
    """The base sensor_msgs/msg/Imu."""

    type: str = "sensor_msgs/msg/Imu"
    frame: FrameName = "base_link"

    @model_validator(mode="after")
    def _role_type(self) -> ImuTopic:
        return _check_role(self, "sensor_msgs/msg/Imu")


class OdometryTopic(TopicSpec):
    """An optional nav_msgs/msg/Odometry of the base (world pose and twist)."""

    type: str = "nav_msgs/msg/Odometry"

    @model_validator(mode="after")
    def _role_type(self) -> OdometryTopic:
        return _check_role(self, "nav_msgs/msg/Odometry")


Topic = TypeVar("Topic", bound="TopicSpec")


def _check_role(topic: Topic, expected: str) -> Topic:
    if topic.type != expected:
        raise ValueError(f"expected message type {expected} for this topic, got {topic.type}")
    return topic


class TopicsSpec(Section):
    """Every topic the conductor records and the analysis reads."""

    joint_states: JointStatesTopic
    left_wrench: WrenchTopic
    right_wrench: WrenchTopic
    imu: ImuTopic
    odometry: OdometryTopic | None = None
    extra: list[TopicSpec] = Field(default_factory=list, max_length=100)

    def all(self) -> list[TopicSpec]:
        """All configured topics, the fixed roles first."""
        fixed = [self.joint_states, self.left_wrench, self.right_wrench, self.imu]
        return fixed + ([self.odometry] if self.odometry else []) + list(self.extra)

    @model_validator(mode="after")
    def _unique(self) -> TopicsSpec:
        seen: set[str] = set()
        for topic in self.all():
            if topic.name in seen:
                raise ValueError(f"expected every topic once, got {topic.name} twice")
            seen.add(topic.name)
        return self


class ControllerSpec(Section):
    """How the conductor commands the walking controller: its kind, node and services (conductor/run/walking.py)."""

    kind: Literal["walk_steps", "footsteps", "manual"]
    node: RosName = "/walking_controller"
    start_service: RosName = "/walking_controller/start"
    stop_service: RosName = "/walking_controller/stop"
    reset_service: RosName | None = "/walking_controller/reset"
    footsteps_topic: RosName = "/walking_controller/footsteps"
    status_topic: RosName | None = "/walking_controller/status"
    step_width: Annotated[Real, Field(ge=0.02, le=1.0)] = Field(
        0.15, description="lateral distance between the feet of a footstep plan, m")

    @field_validator("stop_service", "reset_service")
    @classmethod
    def _distinct(cls, service: str | None, info: ValidationInfo) -> str | None:
        """Start, stop and reset are three services: a stop that is the start service would start a walk."""
        earlier = ("start_service",) if info.field_name == "stop_service" else ("start_service", "stop_service")
        for key in earlier:
            if service is not None and info.data.get(key) == service:
                raise ValueError(f"expected a service other than {key} ({service}): start, stop and reset must "
                                 "be distinct services")
        return service


class ProtocolSpec(Section):
    """The I3SA protocol parameters; the defaults are the paper's."""

    distance: Annotated[Real, Field(ge=0.1, le=100.0)] = 4.0  # m; 0.1 m is at least one step at any ratio
    start_ratio: Annotated[Real, Field(ge=0.01, le=2.0)] = 0.20
    ratio_increment: Annotated[Real, Field(ge=0.001, le=1.0)] = 0.05
    max_ratio: Ratio = 1.00
    successes_to_advance: Count = 3
    attempts_per_level: Count = 3

    @model_validator(mode="after")
    def _range(self) -> ProtocolSpec:
        if self.max_ratio < self.start_ratio:
            raise ValueError(f"expected max_ratio >= start_ratio ({self.start_ratio}), got {self.max_ratio}")
        if self.successes_to_advance > self.attempts_per_level:
            raise ValueError(
                f"expected successes_to_advance <= attempts_per_level ({self.attempts_per_level}), "
                f"got {self.successes_to_advance}"
            )
        levels = math.floor((self.max_ratio - self.start_ratio) / self.ratio_increment + 1e-9) + 1
        if levels > MAX_LEVELS:
            raise ValueError(f"expected at most {MAX_LEVELS} levels from start_ratio to max_ratio, got {levels} "
                             f"(ratio_increment {self.ratio_increment})")
        return self


class FallDetectionSpec(Section):
    """Thresholds the trial monitor uses when the controller reports no status."""

    tilt_threshold_deg: Annotated[Real, Field(ge=5, lt=90)] = 45.0
    rest_speed: Annotated[Real, Field(ge=0.001, le=1.0)] = Field(
        0.02, description="base speed (m/s) below which the robot is at rest")
    rest_time: Seconds = Field(0.5, description="seconds at rest after the last touch-down to call a trial done")


class SimRates(Section):
    """Publication rates of the simulated sensors, Hz."""

    joint_states: Rate = 500.0
    wrench: Rate = 1000.0
    imu: Rate = 500.0


class SimNoise(Section):
    """Standard deviations of the simulated sensor noise (seeded Gaussian)."""

    joint_position: Annotated[Real, Field(ge=0, le=1.0)] = 1e-4
    joint_velocity: Annotated[Real, Field(ge=0, le=10.0)] = 1e-3
    force: Annotated[Real, Field(ge=0, le=1000.0)] = 0.5
    torque: Annotated[Real, Field(ge=0, le=100.0)] = 0.05
    gyro: Annotated[Real, Field(ge=0, le=10.0)] = 1e-3
    accel: Annotated[Real, Field(ge=0, le=100.0)] = 1e-2


class SimSettings(Section):
    """Settings of `i3sa sim` for a simulated robot: capability, rates, noise, ground truth."""

    capability: Ratio = Field(description="step-length ratio around which falls become likely")
    fall_steepness: Annotated[Real, Field(gt=0, le=10_000.0)] = Field(
        60.0, description="slope of the logistic fall probability, 1/ratio")
    seed: Annotated[int, Strict(), Field(ge=0, lt=2**32)] = 0
    rates: SimRates = Field(default_factory=SimRates)
    noise: SimNoise = Field(default_factory=SimNoise)
    ground_truth: Flag = True
    wrench_sensor_height: Annotated[Real, Field(ge=0, le=1.0)] = 0.04


class RobotConfig(Section):
    """A whole robot config file."""

    name: str
    description: str = Field("", max_length=1000)
    model: ModelSpec
    leg_length: Annotated[Real, Field(gt=0.05, le=3.0)] = Field(description="sole to base link in the null pose, m")
    mass: Annotated[Real, Field(ge=0.1, le=1000.0)] = Field(description="normalisation mass for the angular momentum, kg")
    gravity: Annotated[Real, Field(ge=1.0, le=30.0)] = 9.81
    sole: SoleSpec
    topics: TopicsSpec
    controller: ControllerSpec
    step_times: dict[Real, Annotated[Real, Field(ge=0.1, le=10)]] = Field(
        description="step time (s) per step-length ratio; a level uses the entry of the largest ratio <= its own"
    )
    protocol: ProtocolSpec = Field(default_factory=ProtocolSpec)
    fall_detection: FallDetectionSpec = Field(default_factory=FallDetectionSpec)
    sim: SimSettings | None = None

    @field_validator("name")
    @classmethod
    def _safe_name(cls, name: str) -> str:
        if not ROBOT_NAME.fullmatch(name):
            raise ValueError("expected a robot name of letters, digits, _ . - (at most 64, starting with a letter or "
                             f"digit; it names files and database rows), got {name!r}")
        return name

    @field_validator("step_times")
    @classmethod
    def _step_times(cls, table: dict[float, float]) -> dict[float, float]:
        if not table:
            raise ValueError("expected at least one ratio: step_time entry")
        if len(table) > MAX_LEVELS:
            raise ValueError(f"expected at most {MAX_LEVELS} step_times entries, got {len(table)}")
        for ratio in table:
            if not 0 < ratio <= 2 or math.isnan(ratio):
                raise ValueError(f"expected step-length ratios in (0, 2], got {ratio}")
        return dict(sorted(table.items()))

    @field_validator("sim")
    @classmethod
    def _sim_rates_within_silence(cls, sim: SimSettings | None, info: ValidationInfo) -> SimSettings | None:
        """A simulated stream must publish more often than its topic may stay silent, or the link counts as lost."""
        topics = info.data.get("topics")
        if sim is None or topics is None:
            return sim
        streams = (("joint_states", topics.joint_states), ("wrench", topics.left_wrench),
                   ("wrench", topics.right_wrench), ("imu", topics.imu))
        for rate_key, topic in streams:
            rate = getattr(sim.rates, rate_key)
            if 1.0 / rate >= topic.max_silence:
                raise ValueError(f"expected sim.rates.{rate_key} faster than once per max_silence of {topic.name} "
                                 f"({topic.max_silence} s), got {rate} Hz")
        return sim

    @model_validator(mode="after")
    def _steps_bounded(self) -> RobotConfig:
        p = self.protocol
        steps = math.ceil(p.distance / (p.start_ratio * self.leg_length) - 1e-9)
        if steps > MAX_STEPS:
            raise ValueError(f"expected at most {MAX_STEPS} steps per trial, got {steps} at the start ratio "
                             f"(protocol.distance {p.distance} m / ({p.start_ratio} x leg_length {self.leg_length} m))")
        return self

    @model_validator(mode="after")
    def _step_times_cover_start(self) -> RobotConfig:
        first = min(self.step_times)
        if first > self.protocol.start_ratio + 1e-9:
            raise ValueError(
                f"expected step_times to start at or below the start ratio {self.protocol.start_ratio}, "
                f"got the first entry at {first}"
            )
        return self

    def step_time(self, ratio: float) -> float:
        """The step time for a level: the table entry of the largest ratio not above `ratio`."""
        chosen = next(iter(self.step_times.values()))
        for table_ratio, seconds in self.step_times.items():
            if table_ratio <= ratio + 1e-9:
                chosen = seconds
        return chosen
