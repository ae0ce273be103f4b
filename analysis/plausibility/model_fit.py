"""Does the robot config and model fit the recording: the weight on the feet, and the joints recorded.

A recording analysed with another robot's config keeps its shapes and gives numbers with the wrong mass, leg
length and joints. What shows it without any kinematics: the feet carry the recorded robot's weight, not the
config's, and the recording names joints the model does not have (a joint the model has and the recording lacks
is refused by the readers).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from analysis.plausibility.findings import Finding, Severity
from analysis.plausibility.streams import StreamNames
from analysis.trial_data import TrialData

G = 9.81
STANDING_SHARE = 0.1
WEIGHT_WARN = (0.7, 1.3)
WEIGHT_REFUSE = (0.5, 2.0)
MIN_STANDING_SAMPLES = 10
LISTED = 5


def body_weight(trial: TrialData, mass: float, names: StreamNames) -> list[Finding]:
    """Compare the feet's total normal force with the config's weight m g: refuse outside 0.5..2, warn outside
    0.7..1.3.

    The median over the samples on which the feet carry at least `STANDING_SHARE` (10 %) of the weight (a robot
    lying after a fall, or lifted, is left out): over a walk from rest to rest the mean vertical force is the
    weight. Sensors above the sole do not weigh the feet below them (REEM-C runs: 0.80-0.88 of the config's
    77.5 kg; the simulator 1.00). Another robot's config is off by its ratio of masses (sim-small in
    sim-reemc's config: 0.39), a factor 2 is never the same robot.
    """
    total = trial.left.force[:, 2] + trial.right.force[:, 2]
    weight = mass * G
    standing = np.isfinite(total) & (total > STANDING_SHARE * weight)
    if int(np.count_nonzero(standing)) < MIN_STANDING_SAMPLES:
        return []
    ratio = float(np.median(total[standing])) / weight
    (warn_low, warn_high), (low, high) = WEIGHT_WARN, WEIGHT_REFUSE
    if warn_low <= ratio <= warn_high:
        return []
    refuse = not low <= ratio <= high
    bounds = (low, high) if refuse else (warn_low, warn_high)
    return [Finding(
        "model-fit", Severity.REFUSE if refuse else Severity.WARN, f"{names.left_wrench}, {names.right_wrench}",
        ratio, bounds[1] if ratio > 1 else bounds[0],
        f"the feet ({names.left_wrench}, {names.right_wrench}) carry a median {ratio * weight:.0f} N, {ratio:.2f} "
        f"times the config's weight ({mass:g} kg × g = {weight:.0f} N; expected {bounds[0]:g}..{bounds[1]:g}): "
        "another robot's config, or forces not in N?")]


def unknown_joints(recorded: Sequence[str], model_joints: Sequence[str], names: StreamNames) -> list[Finding]:
    """Warn of recorded joints the model lacks (their motion is ignored: a reduced model, or another robot's?).

    A `_link` name stands for the `_joint` of the same name, as the CSV reader reads it."""
    known = set(model_joints)
    missing = [j for j in recorded if j not in known and j.replace("_link", "_joint") not in known]
    if not missing:
        return []
    listed = ", ".join(missing[:LISTED]) + (" ..." if len(missing) > LISTED else "")
    return [Finding(
        "model-fit", Severity.WARN, names.joints, float(len(missing)), 0.0,
        f"{len(missing)} of the {len(recorded)} joints in {names.joints} are not in the model ({listed}): their "
        "motion is ignored (a reduced model, or another robot's?)")]
