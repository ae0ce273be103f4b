"""The walk the joint angles show against the one commanded: its length, its steps, and a success that stopped short.

`measure_walk` takes, from the soles' world positions, the distance the point between the soles moved from the
first sample to the last, and the step length the I3SA way (the largest fore-aft distance between the soles in
each double support, along the walk; the median over the double supports). The simulator's planner puts the feet
(N - 1/2) × L on after N steps of L (`sim.footsteps`), and that is the planned distance here; the REEM-C runs of
eb_hum_bench cover 0.97-1.00 of it (3.94-4.06 m for 14 × 0.30 m and 24 × 0.17 m) with steps 0.96 of the
commanded length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.events import ContactEvents
from analysis.outcomes import SUCCESS
from analysis.plausibility.findings import Finding, Severity
from analysis.plausibility.soles import SoleTrack, runs

MIN_DISTANCE = 0.2
MIN_DOUBLE_SUPPORTS = 3
STEP_LENGTH_RATIO = (0.7, 1.4)
SHORT_SHARE = 0.75
MIN_STEPS_FOR_DISTANCE = 3


@dataclass(frozen=True)
class WalkMeasures:
    """What the kinematics show of a walk: distance (m), step length (m, None when too few double supports or
    no walk direction), the number of double supports it is taken over, and the touch-downs of both feet."""

    distance: float
    step_length: float | None
    double_supports: int
    touchdowns: int
    end: float


def measure_walk(track: SoleTrack, events: ContactEvents) -> WalkMeasures:
    """The `WalkMeasures` of a trial (module docstring)."""
    middle = (track.left[:, :2] + track.right[:, :2]) / 2
    displacement = middle[-1] - middle[0]
    distance = float(np.hypot(*displacement))
    touchdowns = int(events.left_events.td_index.size + events.right_events.td_index.size)
    end = float(track.t[-1])
    supports = runs(events.left & events.right)
    if distance < MIN_DISTANCE or len(supports) < MIN_DOUBLE_SUPPORTS:
        return WalkMeasures(distance, None, len(supports), touchdowns, end)
    direction = displacement / distance
    apart = (track.left[:, :2] - track.right[:, :2]) @ direction
    lengths = [float(np.max(np.abs(apart[a:b]))) for a, b in supports]
    return WalkMeasures(distance, float(np.median(lengths)), len(supports), touchdowns, end)


def step_length_fit(measures: WalkMeasures, commanded: float | None) -> list[Finding]:
    """Warn when the steps measured with this model are outside 0.7..1.4 of the commanded step length.

    The step length is a share of the leg length, so a recording analysed with the model of a robot of another
    size measures steps longer or shorter by the ratio of the legs (sim-small in sim-reemc's model: 1.56); real
    robots step close to the command (REEM-C 0.96, the simulator 1.00), and one that takes steps 30 % short is
    worth a word in any case.
    """
    if commanded is None or commanded <= 0 or measures.step_length is None:
        return []
    ratio = measures.step_length / commanded
    low, high = STEP_LENGTH_RATIO
    if low <= ratio <= high:
        return []
    return [Finding(
        "model-fit", Severity.WARN, "step length", measures.step_length, commanded * (high if ratio > high else low),
        f"the steps measured with this model are {measures.step_length:.3f} m (median of {measures.double_supports} "
        f"double supports), {ratio:.2f} times the level's {commanded:.3f} m (expected {low:g}..{high:g}): the model or "
        "config of a robot of another size?")]


def short_walk(outcome: str, outcome_source: str, measures: WalkMeasures, step_count: int | None,
               step_length: float | None) -> list[Finding]:
    """Warn when a trial counted as a success holds fewer touch-downs than commanded steps, or covers less than
    `SHORT_SHARE` (75 %) of the planned (N - 1/2) × L (for N >= 3: a robot that closes with a last half-step covers
    (N - 1) L, 80 % of it at N = 3, and the REEM-C runs 97 %): the recording ends before the walk did."""
    if outcome != SUCCESS or step_count is None:
        return []
    findings = []
    if measures.touchdowns < step_count:
        findings.append(Finding(
            "short-walk", Severity.WARN, "touch-downs", float(measures.touchdowns), float(step_count),
            f"counted as a success ({outcome_source}) but the recording holds {measures.touchdowns} touch-downs of "
            f"the {step_count} commanded steps and ends at {measures.end:.2f} s: cut before the walk ended?"))
    if step_length is not None and step_length > 0 and step_count >= MIN_STEPS_FOR_DISTANCE:
        planned = (step_count - 0.5) * step_length
        if measures.distance < SHORT_SHARE * planned:
            findings.append(Finding(
                "short-walk", Severity.WARN, "distance", measures.distance, SHORT_SHARE * planned,
                f"counted as a success ({outcome_source}) but the soles moved {measures.distance:.2f} m of the planned "
                f"{planned:.2f} m (({step_count} - 1/2) × {step_length:.3f} m; bound {SHORT_SHARE:.0%}): the walk "
                "ended early, or the recording did?"))
    return findings
