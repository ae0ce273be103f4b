"""The fall detector and the at-rest check on analytic tilt signals, then on the simulator's own falls (offline)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.fall_detection import FallThresholds, base_tilt, detect_fall, ends_at_rest, largest_lean_onset, smoothed

RATE = 200.0
T = np.arange(0.0, 8.0, 1.0 / RATE)


def tilt_of(onset: float | None, rate: float = 0.5, sway_deg: float = 2.0, top: float | None = None) -> np.ndarray:
    """A walking tilt (1 Hz sway of `sway_deg`, >= 0) that, from `onset`, rotates at `rate` rad/s up to `top`."""
    sway = np.radians(sway_deg) * 0.5 * (1 - np.cos(2 * np.pi * T))
    if onset is None:
        return sway
    rise = np.clip(T - onset, 0.0, None) * rate
    if top is not None:
        rise = np.minimum(rise, top)
    return np.where(T >= onset, np.maximum(sway[np.searchsorted(T, onset)] + rise, sway), sway)


def everything(value: bool) -> np.ndarray:
    return np.full(T.size, value)


def test_tilt_from_quaternions():
    angle = np.linspace(0.0, 1.2, 50)
    quat = np.column_stack([np.sin(angle / 2) * 0.6, np.sin(angle / 2) * 0.8, 0 * angle, np.cos(angle / 2)])
    np.testing.assert_allclose(base_tilt(quat), angle, atol=1e-12)
    yaw = np.column_stack([0 * angle, 0 * angle, np.sin(angle / 2), np.cos(angle / 2)])
    np.testing.assert_allclose(base_tilt(yaw), 0.0, atol=1e-7)


def test_smoothing_keeps_a_ramp_and_its_length():
    ramp = 3.0 * T
    out = smoothed(T, ramp)
    assert out.shape == ramp.shape
    np.testing.assert_allclose(out[10:-10], ramp[10:-10], atol=1e-9)


@pytest.mark.parametrize("onset", [2.0, 4.5, 6.3])
def test_a_rotation_past_45_degrees_is_a_fall_tipping_at_its_start(onset):
    # The sway peaks at 2 deg; from `onset` the body rotates at 0.5 rad/s: 45 deg is passed ~1.5 s later.
    finding = detect_fall(T, tilt_of(onset, 0.5, 2.0), everything(False), np.full(T.size, np.nan), 0)
    assert finding.fell and finding.by == "tilt" and finding.max_tilt_deg > 45
    # Back from the excursion to the walking level (median sway 1 deg + 0.5 deg): an onset in a sway trough (2.0,
    # 6.3 s: 0.1 and 0.9 deg) is found within a few samples; one at a sway crest (4.5 s) merges with the sway's
    # own rise, which leaves the level 0.15 s earlier - the most a 1 Hz, 2 deg sway can blur the onset.
    assert abs(finding.tipping_time - onset) < (0.2 if onset == 4.5 else 0.06), finding


def test_no_fall_while_walking_upright_and_none_before_the_walk():
    assert not detect_fall(T, tilt_of(None, sway_deg=2.3), everything(True), everything(0.05), 0).fell
    tilted_start = np.where(T < 1.0, np.radians(60.0), 0.0)  # lying before the walk started (first toe-off at 1 s)
    assert not detect_fall(T, tilted_start, everything(True), everything(0.05), int(RATE * 1.5)).fell


def test_a_fall_lifted_up_again_within_the_recording_is_still_a_fall():
    tilt = tilt_of(3.0, 1.0)
    tilt = np.where(T > 5.0, 0.0, tilt)  # 2 rad by 5 s, then stood up by the lift
    finding = detect_fall(T, tilt, everything(True), everything(0.05), 0)
    assert finding.fell and finding.by == "tilt" and abs(finding.tipping_time - 3.0) < 0.06


def test_caught_by_the_harness_at_20_degrees():
    tilt = tilt_of(3.0, 0.5, top=np.radians(20.0))
    lying = detect_fall(T, tilt, T < 3.8, np.where(T < 3.8, 0.05, np.nan), 0)  # feet off the ground from 3.8 s
    assert lying.fell and lying.by == "end_leaning" and abs(lying.tipping_time - 3.0) < 0.06
    outside = detect_fall(T, tilt, everything(True), np.where(T < 3.5, 0.05, -0.08), 0)  # held, CoM beyond the soles
    assert outside.fell and "capture point 8.0 cm outside" in outside.detail
    standing = detect_fall(T, tilt, everything(True), everything(0.03), 0)  # leaning but on its feet: no fall
    assert not standing.fell


def test_thresholds_come_from_the_robot_config():
    from robot_config.schema import FallDetectionSpec

    spec = FallDetectionSpec(tilt_threshold_deg=30.0, rest_time=0.8)
    th = FallThresholds.from_config(spec)
    assert (th.tilt_deg, th.rest_time, th.lean_deg) == (30.0, 0.8, 10.0)
    tilt = tilt_of(3.0, 0.5, top=np.radians(35.0))
    assert detect_fall(T, tilt, everything(True), everything(0.05), 0, th).by == "tilt"
    assert not detect_fall(T, tilt, everything(True), everything(0.05), 0).fell  # 45 deg: not reached, on its feet


def test_largest_lean_onset_for_a_stated_fall():
    tilt = tilt_of(3.0, 0.5, top=np.radians(15.0))
    assert abs(largest_lean_onset(T, tilt, 0) - 3.0) < 0.06
    assert largest_lean_onset(T, tilt_of(None), 0) is None


def test_at_rest_needs_both_feet_the_capture_point_inside_and_the_base_upright():
    upright = tilt_of(None)
    assert ends_at_rest(T, everything(True), everything(True), everything(0.05), upright) == (True, "")
    one_foot = np.where(T > 7.7, False, True)
    assert not ends_at_rest(T, everything(True), one_foot, everything(0.05), upright)[0]
    leaving = np.where(T > 7.9, -0.01, 0.05)
    assert "capture point" in ends_at_rest(T, everything(True), everything(True), leaving, upright)[1]
    leaning = np.where(T > 7.6, np.radians(12.0), 0.0)
    assert "leans" in ends_at_rest(T, everything(True), everything(True), everything(0.05), leaning)[1]
    short = T[:50]
    assert not ends_at_rest(short, short > -1, short > -1, short * 0 + 0.05, short * 0)[0]
