"""Contact detection at 10 N, debounce, sub-sample event times, conversion to EUROBENCH gait events."""

import numpy as np

from analysis.events import contacts_from_masks, debounce, detect_contacts
from analysis.gait_events import events_to_contacts
from testkit import synthetic_trial as st


def test_debounce_removes_short_blips_and_dropouts_but_keeps_edges():
    mask = np.array([1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0, 1, 1, 1, 1, 0], dtype=bool)
    out = debounce(mask, 2)
    assert out.tolist() == [1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 0]


def test_events_on_the_synthetic_schedule_are_analytic():
    sched = st.schedule(12.0)
    t = np.arange(0, 12.0, 1e-3)
    weight = 48 * 9.81
    fl, fr = st.vertical_loads(sched, t, weight)
    ev = detect_contacts(t, fl, fr)
    # touch-downs: the load ramps linearly from 0 over the DS, so 10 N is reached 10/W * T_ds after the TD
    lag = 10.0 / weight * sched.double
    # (the final DS hands over only half the weight, so its lag is doubled)
    last_td = max(a for a, _ in (*sched.left[1:], *sched.right[1:]))
    for intervals, events in ((sched.right, ev.right_events), (sched.left, ev.left_events)):
        expected = [a + (2 * lag if a == last_td else lag) for a, _ in intervals[1:]]
        np.testing.assert_allclose(events.td_time, expected, atol=1e-9)
    # toe-offs: the trailing foot's load falls to 0 at the end of the DS; the crossing precedes it by the same lag
    # the first toe-off leaves the even standing split in one step: the crossing lies within the last sample
    assert abs(ev.right_events.to_time[0] - sched.right[0][1]) <= 1e-3
    np.testing.assert_allclose(ev.right_events.to_time[1:], [b - lag for _, b in sched.right[1:-1]], atol=1e-9)
    np.testing.assert_allclose(ev.left_events.to_time, [b - lag for _, b in sched.left[:-1]], atol=1e-9)


def test_noise_at_the_threshold_does_not_create_events():
    rng = np.random.default_rng(3)
    t = np.arange(0, 3, 0.002)
    fz = np.where((t > 1) & (t < 2), 400.0, 0.0) + np.where(np.abs(t - 1) < 0.01, 10.0, 0.0)
    fz = fz + rng.normal(0, 0.5, t.size) + 9.8 * (np.abs(t - 1) < 0.01)
    ev = detect_contacts(t, fz, 400 + 0 * t)
    assert ev.left_events.td_index.size == 1 and ev.left_events.to_index.size == 1
    assert abs(ev.left_events.to_time[0] - 2.0) < 0.003


def test_gait_events_round_trip_through_framelist():
    t = np.arange(0, 4, 0.02)
    left = (t < 1.0) | (t >= 2.0)
    right = t < 3.0
    ev = contacts_from_masks(t, left, right)
    ge = ev.gait_events(t)
    assert ge.l_heel_strike[0] == 0.0 and ge.r_toe_off == (3.0,)
    l2, r2 = events_to_contacts(ge, t)
    assert np.array_equal(l2, left) and np.array_equal(r2, right)
