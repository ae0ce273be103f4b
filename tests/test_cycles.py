"""Gait cycles, cropping, time normalisation and the phase-aligned fall cycle, on the analytic synthetic schedule."""

import dataclasses

import numpy as np

from analysis.cycles import (
    fall_knots,
    fall_window,
    gait_cycles,
    layout_of,
    nominal_layout,
    normalise,
    normalise_fall,
    phase_times,
)
from analysis.events import detect_contacts
from testkit import synthetic_trial as st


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
    expected = [a for a, b in zip(right_to[:-1], right_to[1:], strict=True) if a >= first_half_end and b <= max(left_to + right_to)]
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


def test_layout_is_the_mean_event_positions_and_phase_durations():
    sched, t, ev = schedule_events()
    layout = layout_of([phase_times(t, c) for c in gait_cycles(ev)], "test")
    period = 2 * (sched.single + sched.double)  # SS-L 0.7, DS 0.3, SS-R 0.7, DS 0.3
    # touch-downs are seen when the handed-over load passes 10 N: 15 ms into the double support
    np.testing.assert_allclose(layout.fractions, [0.0, 0.7 / period, 1.0 / period, 1.7 / period], atol=0.02 / period)
    np.testing.assert_allclose(layout.durations, [0.7, 0.3, 0.7, 0.3], atol=0.02)
    assert layout.double_support == ((layout.fractions[1], layout.fractions[2]), (layout.fractions[3], 1.0))
    assert layout_of([], "none") is None
    nominal = nominal_layout(1.0)
    assert nominal.fractions == (0.0, 0.4, 0.5, 0.9) and nominal.durations == (0.8, 0.2, 0.8, 0.2)


def test_fall_window_keeps_the_events_reached_in_cycle_order():
    sched, t, ev = schedule_events()
    # right toe-offs at 1.5 + 2k, TD_R 0.7 s later, TO_L 1.0 s later, TD_L 1.7 s later
    window = fall_window(t, ev, 8.6)
    assert [k for k, _ in window.events] == ["to_r", "td_r", "to_l"]
    np.testing.assert_allclose([x for _, x in window.events], [7.5, 8.2, 8.5], atol=0.011)
    assert fall_window(t, ev, 1.4) is None  # never lifted a foot before tipping
    mirrored = detect_contacts(t, *st.vertical_loads(sched, t, 400.0)[::-1])  # the left foot swings first
    early = fall_window(t, mirrored, 1.8)
    assert [k for k, _ in early.events] == ["to_l"]  # no right toe-off yet: it starts at the first toe-off


def test_fall_is_aligned_to_the_phases_it_reached():
    sched, t, ev = schedule_events()
    layout = layout_of([phase_times(t, c) for c in gait_cycles(ev)], "test")
    window = fall_window(t, ev, 8.6)  # 0.1 s into the SS-R phase (0.7 s long)
    knot_t, knot_s = fall_knots(window, layout)
    np.testing.assert_allclose(knot_s[:3], layout.fractions[:3])
    expected_tip = layout.fractions[2] + (layout.fractions[3] - layout.fractions[2]) * (8.6 - knot_t[2]) / layout.durations[2]
    assert np.isclose(knot_s[-1], expected_tip) and knot_t[-1] == 8.6
    s, values = normalise_fall(t, t.copy(), window, layout)  # the time itself: its curve is the inverse map
    assert s[0] == 0.0 and s[-1] == knot_s[-1] and np.all(np.diff(s) > 0)
    np.testing.assert_allclose(values, np.interp(s, knot_s, knot_t), atol=1e-9)
    assert np.isclose(values[-1], 8.6)
    late = layout.durations[1] * 0.5  # half-way through the double support after TD_R
    _, s_late = fall_knots(fall_window(t, ev, float(knot_t[1]) + late), layout)
    assert np.isclose(s_late[-1], (layout.fractions[1] + layout.fractions[2]) / 2)
    quick = dataclasses.replace(layout, durations=(0.7, 0.1, 0.7, 0.3))  # a level whose double support is 0.1 s
    _, s_over = fall_knots(fall_window(t, ev, 8.45), quick)  # 0.23 s into it: overdue, capped at TO_L's place
    assert s_over[-1] == layout.fractions[2]


def test_left_first_walk_still_cycles_from_right_toe_off():
    sched = st.schedule(14.0)
    t = np.arange(0, 14.0, 1 / 200.0)
    fl, fr = st.vertical_loads(sched, t, 400.0)
    ev = detect_contacts(t, fr, fl)  # mirrored: the left foot swings first
    cycles = gait_cycles(ev)
    assert cycles and all(ev.right_events.to_index.tolist().count(c.start) == 1 for c in cycles)
    # first half-step: left swing from 1.5 to its touch-down at 2.2; the first cycle starts at the right TO at 2.5
    assert abs(t[cycles[0].start] - 2.5) < 0.011
