"""Is this recording physically consistent with this robot's model and config? Checks beyond the shapes.

`analysis.recording_checks` judges a recording's shape (streams that overlap, gaps, a foot ever loaded); these
checks judge its physics, each a small pure function over `TrialData` returning `Finding`s (a refusal or a named
warning, with the stream, the seconds, the number measured and the bound, `findings`):

- `check_recording`, on the data as read: units (`units`: foot torques in N·mm, joint torques, joint angles in
  degrees and outside the model's ranges, joint rates in deg/s), frozen streams (`frozen`), the config's weight
  against the feet's load and recorded joints the model lacks (`model_fit`);
- `check_kinematics`, on the preprocessed data and its contacts: the feet's wrenches against the legs'
  kinematics (`feet`: swapped feet, a wrench offset in time from the joints), and what the walk measures
  (`walk.measure_walk`);
- `check_walk`, once the outcome is known: the measured step length against the level's, and a success that
  ends before the planned walk (`walk`).

Every bound is explained where it is defined, with what the eb_hum_bench REEM-C runs and the simulator measure.
`analysis.pipeline` runs them where it runs the shape checks: refusals refuse the recording, warnings join the
result's warnings.
"""

from __future__ import annotations

from dataclasses import dataclass

from analysis.events import ContactEvents
from analysis.model import RobotModel
from analysis.plausibility.feet import stream_offset, swapped_feet
from analysis.plausibility.findings import Finding, Severity, refusal_reason, warning_texts
from analysis.plausibility.frozen import frozen_streams
from analysis.plausibility.model_fit import body_weight, unknown_joints
from analysis.plausibility.soles import sole_track
from analysis.plausibility.streams import CSV_STREAMS, StreamNames, bag_streams
from analysis.plausibility.units import foot_torque_units, joint_angle_units, joint_rate_units, joint_torque_units
from analysis.plausibility.walk import WalkMeasures, measure_walk, short_walk, step_length_fit
from analysis.trial_data import TrialData

__all__ = ["CSV_STREAMS", "Finding", "KinematicReport", "RecordingReport", "Severity", "StreamNames",
           "WalkMeasures", "bag_streams", "check_kinematics", "check_recording", "check_walk", "refusal_reason",
           "warning_texts"]


@dataclass(frozen=True)
class RecordingReport:
    """The findings on a recording as read, and its frozen stretches (start, end) s, to be treated like gaps."""

    findings: tuple[Finding, ...]
    frozen: tuple[tuple[float, float], ...]


def check_recording(trial: TrialData, model: RobotModel, mass: float, leg_length: float,
                    names: StreamNames) -> RecordingReport:
    """Units, frozen streams and the config's fit, on the data as read (module docstring)."""
    frozen = frozen_streams(trial, names)
    findings = [*body_weight(trial, mass, names), *foot_torque_units(trial, model, mass, names),
                *joint_torque_units(trial, mass, leg_length, names), *joint_angle_units(trial, model, names),
                *joint_rate_units(trial, names), *frozen.findings,
                *unknown_joints(trial.recorded_joints, model.joint_names, names)]
    return RecordingReport(tuple(findings), tuple(frozen.spans))


@dataclass(frozen=True)
class KinematicReport:
    """The findings of the wrenches against the kinematics, and the walk the kinematics show."""

    findings: tuple[Finding, ...]
    walk: WalkMeasures


def check_kinematics(model: RobotModel, full: TrialData, events: ContactEvents, names: StreamNames) -> KinematicReport:
    """Swapped feet and a wrench out of step with the joints, on the preprocessed data (module docstring)."""
    track = sole_track(model, full)
    findings = [*swapped_feet(track, events, names), *stream_offset(track, events, names)]
    return KinematicReport(tuple(findings), measure_walk(track, events))


def check_walk(walk: WalkMeasures, outcome: str, outcome_source: str, step_count: int | None,
               step_length: float | None) -> tuple[Finding, ...]:
    """The measured steps against the level's, and a success short of the planned walk (module docstring)."""
    return (*step_length_fit(walk, step_length), *short_walk(outcome, outcome_source, walk, step_count, step_length))
