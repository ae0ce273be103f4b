"""The names a recording's streams go by in messages: the bag's topics, or the CSV folder's files."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class StreamNames:
    """What to call each stream of a `TrialData` in a finding (a topic or a file name)."""

    joints: str = "/joint_states"
    joint_rates: str = "/joint_states (velocity)"
    joint_torques: str = "/joint_states (effort)"
    base: str = "base pose"
    imu: str = "imu"
    left_wrench: str = "left wrench"
    right_wrench: str = "right wrench"


CSV_STREAMS = StreamNames(joints="pos.csv", joint_rates="vel.csv", joint_torques="trq.csv", base="pos.csv (base)",
                          imu="imu", left_wrench="ftl.csv", right_wrench="ftr.csv")
"""The files of an EUROBENCH / eb_hum_bench trial folder (`analysis.sources.csv_folder`)."""


def bag_streams(joint_states: str, left_wrench: str, right_wrench: str, imu: str, odometry: str | None) -> StreamNames:
    """The topics of a bag, as the robot config names them."""
    return StreamNames(joints=joint_states, joint_rates=f"{joint_states} (velocity)",
                       joint_torques=f"{joint_states} (effort)", base=odometry or "base pose", imu=imu,
                       left_wrench=left_wrench, right_wrench=right_wrench)
