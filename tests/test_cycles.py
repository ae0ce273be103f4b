"""Gait cycles, cropping, time normalisation and the tipping time, on the analytic synthetic schedule."""

import numpy as np

from analysis import synthetic_trial as st
from analysis.cycles import base_tilt, fall_cycle, gait_cycles, normalise, tipping_index
from analysis.events import detect_contacts


def schedule_events(duration=14.0, rate=200.0):
    sched = st.schedule(duration)
    t = np.arange(0, duration, 1 / rate)
    fl, fr = st.vertical_loads(sched, t, 400.0)
    return sched, t, detect_contacts(t, fl, fr)


def test_cycles_are_to_r_to_to_r_without_first_and_last_half_steps():
    sched, t, ev = schedule_events()
    cycles = gait_cycles(ev)
    right_to = [b for _, b in sched.right[:-1]]  # 1.5, 3.5, 5.5, ...
    left_to = [b for _, b in sched.left[:-1]]
    # first toe-off is the right's at 1.5 (first half-step, ends at its TD 2.2): the cycle starting at 1.5 goes
    first_half_end = sched.right[1][0]
    starts = [t[c.start] for c in cycles]
    expected = [a for a, b in zip(right_to[:-1], right_to[1:]) if a >= first_half_end and b <= max(left_to + right_to)]
    np.testing.assert_allclose(starts, expected, atol=0.011)
    assert len(cycles) == len(expected) >= 3
    for c in cycles:
        assert c.start < c.td_r < c.to_l < c.td_l < c.stop
        assert np.all(ev.left[c.start:c.to_l]) and not np.any(ev.right[c.start:c.td_r])
        np.testing.assert_allclose(t[c.stop] - t[c.start], 2 * (sched.single + sched.double), atol=0.011)


def test_normalise_linear_signal_is_exact():
    t = np.linspace(0, 10, 1001)
    y = np.column_stack([3 * t, -t])
    out = normalise(t, y, 100, 300)
    np.testing.assert_allclose(out[:, 0], 3 * np.linspace(1, 3, 101), atol=1e-12)
    assert out.shape == (101, 2)


def test_normalise_skips_nan_and_pads_a_short_cycle():
    t = np.linspace(0, 1, 11)
    y = t.copy()
    y[5] = np.nan
    np.testing.assert_allclose(normalise(t, y, 0, 10), np.linspace(0, 1, 101), atol=1e-12)
    short = normalise(t, y, 0, 4, duration=0.8)
    assert np.isnan(short[60]) and np.isclose(short[50], 0.4)


def test_tipping_by_tilt_and_by_cop_at_the_edge():
    t = np.arange(0, 5, 0.01)
    angle = np.where(t > 3.0, (t - 3.0) * 0.5, 0.0)  # tilting about y from 3 s at 0.5 rad/s
    quat = np.column_stack([0 * t, np.sin(angle / 2), 0 * t, np.cos(angle / 2)])
    np.testing.assert_allclose(base_tilt(quat), angle, atol=1e-12)
    ss = np.ones(t.size, dtype=bool)
    k = tipping_index(t, base_tilt(quat), np.full(t.size, 0.05), ss)
    assert abs(t[k] - (3.0 + np.radians(10) / 0.5)) < 0.011
    d_bp = np.where(t > 2.5, 0.001, 0.05)
    assert abs(t[tipping_index(t, base_tilt(quat), d_bp, ss)] - 2.51) < 1e-9
    brief = np.where((t > 1.0) & (t < 1.05), 0.0, 0.05)  # a 50 ms touch of the edge is not a fall
    assert tipping_index(t, 0 * t, brief, ss) is None


def test_fall_cycle_starts_at_the_last_right_toe_off():
    sched, t, ev = schedule_events()
    tip = int(np.searchsorted(t, 8.0))
    start, stop = fall_cycle(ev, tip, gait_cycles(ev))
    assert abs(t[start] - 7.5) < 0.011 and stop == tip


def test_left_first_walk_still_cycles_from_right_toe_off():
    sched = st.schedule(14.0)
    t = np.arange(0, 14.0, 1 / 200.0)
    fl, fr = st.vertical_loads(sched, t, 400.0)
    ev = detect_contacts(t, fr, fl)  # mirrored: the left foot swings first
    cycles = gait_cycles(ev)
    assert cycles and all(ev.right_events.to_index.tolist().count(c.start) == 1 for c in cycles)
    # first half-step: left swing from 1.5 to its touch-down at 2.2; the first cycle starts at the right TO at 2.5
    assert abs(t[cycles[0].start] - 2.5) < 0.011
