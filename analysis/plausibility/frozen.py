"""Frozen streams: a sensor stream that repeats one message for a while when the others say the robot moves.

A driver that stops updating keeps publishing its last value; the analysis would read a robot standing still in
that stream while the others walk on. Real sensors are noisy: their values change from one sample to the next
(the REEM-C files repeat a whole row at most once in a row, the simulator's topics never). So a stretch of at
least `FROZEN_S` in which every channel of a stream keeps its value (within `SAME`) is frozen when another stream
is *live* through it, changing at `LIVE_SHARE` of its samples or more: for a kinematic stream (joint angles,
joint rates, base pose, IMU) another kinematic stream, for a foot wrench any other stream. Noise-free data make
no such claim: a body whose kinematic streams are all still, or move only for part of the stretch (the synthetic
test walk, standing still while its load shifts, and its rigid fall), is not judged, and neither is a wrench
reading exactly zero (an unloaded sensor clamped at zero).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from analysis.plausibility.findings import Finding, Severity
from analysis.plausibility.streams import StreamNames
from analysis.trial_data import TrialData

FROZEN_S = 1.0
MIN_SAMPLES = 10
SAME = 1e-9
REFUSE_SHARE = 0.5
LIVE_SHARE = 0.9


@dataclass(frozen=True)
class Stream:
    """One stream's samples on the trial's time base, (n, k), and whether it measures the body's motion."""

    name: str
    values: np.ndarray
    kinematic: bool


def streams_of(trial: TrialData, names: StreamNames) -> list[Stream]:
    """The streams of `trial` that were recorded (not reconstructed): joints, rates, base pose, IMU, wrenches."""
    out = [Stream(names.joints, trial.q[:, 7:], True)]
    if trial.v is not None and trial.v.shape[1] > 6 and np.isfinite(trial.v[:, 6:]).all():
        out.append(Stream(names.joint_rates, trial.v[:, 6:], True))
    if trial.has_base_pose and np.isfinite(trial.q[:, :7]).all():
        out.append(Stream(names.base, trial.q[:, :7], True))
    if trial.imu is not None:
        imu = trial.imu
        out.append(Stream(names.imu, np.hstack([imu.orientation, imu.angular_velocity, imu.linear_acceleration]), True))
    for name, wrench in ((names.left_wrench, trial.left), (names.right_wrench, trial.right)):
        out.append(Stream(name, np.hstack([wrench.force, wrench.torque]), False))
    return out


def still_runs(values: np.ndarray, min_samples: int) -> list[tuple[int, int]]:
    """(first, last) sample indices of every run of at least `min_samples` rows equal (within `SAME`, relative to
    the value's size) to the row before them, the first row of the run included."""
    if values.shape[0] < 2:
        return []
    step = np.abs(np.diff(values, axis=0))
    same = np.all(step <= SAME * np.maximum(1.0, np.abs(values[1:])), axis=1)
    runs = []
    k, n = 0, same.size
    while k < n:
        if not same[k]:
            k += 1
            continue
        start = k
        while k < n and same[k]:
            k += 1
        if k - start + 1 >= min_samples:
            runs.append((start, k))
    return runs


def live(values: np.ndarray, first: int, last: int) -> bool:
    """Whether `values` change from one sample to the next at `LIVE_SHARE` or more of the samples first..last."""
    part = values[first:last + 1]
    if part.shape[0] < 2:
        return False
    moved = np.any(np.abs(np.diff(part, axis=0)) > SAME * np.maximum(1.0, np.abs(part[1:])), axis=1)
    return bool(np.mean(moved) >= LIVE_SHARE)


@dataclass(frozen=True)
class Stretch:
    """Samples first..last of a stream held still while `witness` was live."""

    first: int
    last: int
    witness: str


def frozen_stretches(trial: TrialData, streams: Sequence[Stream]) -> dict[str, list[Stretch]]:
    """Stream name -> the stretches in which it is frozen (module docstring)."""
    t = trial.t
    out: dict[str, list[Stretch]] = {}
    for s in streams:
        witnesses = [w for w in streams if w is not s and (w.kinematic or not s.kinematic)]
        for first, last in still_runs(s.values, MIN_SAMPLES):
            if float(t[last] - t[first]) < FROZEN_S:
                continue
            if not s.kinematic and not np.any(s.values[first]):
                continue
            witness = next((w.name for w in witnesses if live(w.values, first, last)), None)
            if witness is not None:
                out.setdefault(s.name, []).append(Stretch(first, last, witness))
    return out


@dataclass(frozen=True)
class FrozenReport:
    """The frozen streams' findings and every frozen stretch, (start, end) s, to be treated like a gap."""

    findings: list[Finding]
    spans: list[tuple[float, float]]


def frozen_streams(trial: TrialData, names: StreamNames) -> FrozenReport:
    """A finding per frozen stream: a refusal when its frozen stretches cover more than half the recording
    (`REFUSE_SHARE`: too little of it is left to analyse), else a warning naming the stretches, whose gait cycles
    the pipeline leaves out like those over a gap."""
    t = trial.t
    duration = float(t[-1] - t[0]) if t.size > 1 else 0.0
    findings, spans = [], []
    for name, stretches in frozen_stretches(trial, streams_of(trial, names)).items():
        spans += [(float(t[s.first]), float(t[s.last])) for s in stretches]
        seconds = sum(float(t[s.last] - t[s.first]) for s in stretches)
        share = seconds / duration if duration > 0 else 1.0
        where = ", ".join(f"{t[s.first]:.2f}..{t[s.last]:.2f} s" for s in stretches[:3]) \
            + (" ..." if len(stretches) > 3 else "")
        refuse = share > REFUSE_SHARE
        then = "" if refuse else ": no gait cycle overlapping it is used"
        findings.append(Finding(
            "frozen-stream", Severity.REFUSE if refuse else Severity.WARN, name, seconds, FROZEN_S,
            f"{name} repeats one value for {seconds:.2f} s ({share:.0%} of the recording: {where}) while "
            f"{stretches[0].witness} changes at nearly every sample: its sensor or driver stopped updating{then}",
            (float(t[stretches[0].first]), float(t[stretches[-1].last]))))
    return FrozenReport(findings, spans)
