"""The sim's sensor publishers: joint states, ankle wrenches, IMU and ground truth, sent as CDR batches.

One `SensorPublishers.publish` call takes the samples of a stretch of the sensor grid and publishes, per
sensor, the grid indices at which it is due (its decimation of the base rate), stamped on the grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from sim.cdr import CdrBatch, rows_as_bytes
from sim.params import SimParams
from sim.stream import Samples

SENSOR_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
WORLD = "world"
TRUTH_COM = "/sim/ground_truth/com"
TRUTH_COP = "/sim/ground_truth/cop"
TRUTH_BASE = "/sim/ground_truth/base"


def _fill_js(m: JointState, v: np.ndarray) -> None:
    n = len(v) // 2
    m.position, m.velocity = v[:n].tolist(), v[n:].tolist()


def _fill_wrench(m: WrenchStamped, v: np.ndarray) -> None:
    f, t = m.wrench.force, m.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(x) for x in v)


def _fill_imu(m: Imu, v: np.ndarray) -> None:
    o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
    o.x, o.y, o.z, o.w, w.x, w.y, w.z, a.x, a.y, a.z = (float(x) for x in v)


def _fill_point(m: PointStamped, v: np.ndarray) -> None:
    m.point.x, m.point.y, m.point.z = (float(x) for x in v)


def _fill_odom(m: Odometry, v: np.ndarray) -> None:
    p, o = m.pose.pose.position, m.pose.pose.orientation
    tl, ta = m.twist.twist.linear, m.twist.twist.angular
    p.x, p.y, p.z, o.x, o.y, o.z, o.w, tl.x, tl.y, tl.z, ta.x, ta.y, ta.z = (float(x) for x in v)


def raw_publish(pub):
    """The fastest way to send CDR `bytes` on a publisher: the C publisher's publish_raw (2.3 us a message
    against 4.8 us through `Publisher.publish`, which checks the type and takes the handle's lock), falling
    back to `Publisher.publish` when this rclpy has no such attribute. Safe here because the streamer is
    stopped before the node is destroyed."""
    inner = getattr(pub, "_Publisher__publisher", None)
    return getattr(inner, "publish_raw", None) or pub.publish


@dataclass
class _Topic:
    """One sensor topic: its raw publish (takes `bytes`), CDR encoder and decimation of the base grid."""

    publish: object
    encoder: CdrBatch
    decimation: int


class SensorPublishers:
    """Every sensor and ground-truth publisher of the node, with their CDR templates."""

    def __init__(self, node: Node, params: SimParams, joint_names: list[str]) -> None:
        t = params.topics
        self.params = params
        nj = len(joint_names)
        js = JointState()
        js.name = list(joint_names)
        wl, wr = WrenchStamped(), WrenchStamped()
        wl.header.frame_id, wr.header.frame_id = t.left_sensor_frame, t.right_sensor_frame
        imu = Imu()
        imu.header.frame_id = t.imu_frame
        d_js, d_w, d_imu = (params.decimation(r) for r in (params.rate_joint_states, params.rate_wrench,
                                                            params.rate_imu))

        def topic(msg_type, name: str, template, n: int, fill, decimation: int) -> _Topic:
            pub = node.create_publisher(msg_type, name, SENSOR_QOS)
            return _Topic(raw_publish(pub), CdrBatch(template, n, fill), decimation)

        self.js = topic(JointState, t.joint_states, js, 2 * nj, _fill_js, d_js)
        self.wl = topic(WrenchStamped, t.left_wrench, wl, 6, _fill_wrench, d_w)
        self.wr = topic(WrenchStamped, t.right_wrench, wr, 6, _fill_wrench, d_w)
        self.imu = topic(Imu, t.imu, imu, 10, _fill_imu, d_imu)
        self.truth = params.ground_truth
        if self.truth:
            com, cop = PointStamped(), PointStamped()
            com.header.frame_id = cop.header.frame_id = WORLD
            base = Odometry()
            base.header.frame_id, base.child_frame_id = WORLD, "base_link"
            self.com = topic(PointStamped, TRUTH_COM, com, 3, _fill_point, d_js)
            self.cop = topic(PointStamped, TRUTH_COP, cop, 3, _fill_point, d_w)
            self.base = topic(Odometry, TRUTH_BASE, base, 13, _fill_odom, d_js)

    def publish(self, s: Samples, stamps: np.ndarray) -> int:
        """Publish every sensor due at the grid indices `s.index` (stamps in ns); returns the message count."""
        g = s.index
        batches: list[tuple[_Topic, np.ndarray, np.ndarray]] = []

        def due(topic: _Topic) -> np.ndarray:
            return np.nonzero(g % topic.decimation == 0)[0]

        k = due(self.js)
        batches.append((self.js, k, np.hstack([s.joint_pos[k], s.joint_vel[k]])))
        if self.truth:
            batches.append((self.com, k, s.com[k]))
            batches.append((self.base, k, np.hstack([s.base_pos[k], s.imu_quat[k], s.base_vel_body[k],
                                                     s.base_omega_body[k]])))
        k = due(self.wl)
        batches.append((self.wl, k, s.wrench[0, k]))
        batches.append((self.wr, k, s.wrench[1, k]))
        if self.truth:
            batches.append((self.cop, k, s.cop[k]))
        k = due(self.imu)
        batches.append((self.imu, k, np.hstack([s.imu_quat[k], s.imu_gyro[k], s.imu_acc[k]])))
        encoded = [(t.publish, rows_as_bytes(t.encoder.encode(stamps[k], v))) for t, k, v in batches if len(k)]
        count = 0
        for i in range(max((len(rows) for _, rows in encoded), default=0)):
            for publish, rows in encoded:
                if i < len(rows):
                    publish(rows[i])
                    count += 1
        return count
