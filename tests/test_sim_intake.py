"""The sim's intake throttle (sim/intake.py): it slows while a listener is behind, never below real time, and
speeds up again once the listener has caught up."""

from __future__ import annotations

from sim.intake import DECREASE, HOLD_S, LAG_HIGH_S, LAG_LOW_S, IntakeThrottle


def test_a_lagging_listener_lowers_the_cap_from_what_is_actually_sent() -> None:
    t = IntakeThrottle(ceiling=4000.0, floor=1000.0)
    line = t.observe(LAG_HIGH_S + 1.0, now=10.0, sending=3000.0)
    assert t.cap == 3000.0 * DECREASE
    assert line is not None and "1.20 s behind" in line


def test_the_cap_never_goes_below_real_time() -> None:
    t = IntakeThrottle(ceiling=4000.0, floor=1000.0)
    for i in range(50):
        t.observe(5.0, now=i * HOLD_S, sending=t.cap)
    assert t.cap == 1000.0


def test_it_waits_for_a_change_to_show_before_the_next() -> None:
    t = IntakeThrottle(ceiling=4000.0, floor=1000.0)
    t.observe(1.0, now=0.0, sending=4000.0)
    first = t.cap
    assert t.observe(1.0, now=HOLD_S / 2, sending=4000.0) is None
    assert t.cap == first


def test_a_caught_up_listener_lets_it_speed_up_again_to_the_ceiling() -> None:
    t = IntakeThrottle(ceiling=4000.0, floor=1000.0)
    t.observe(1.0, now=0.0, sending=1000.0)
    assert t.cap == 1000.0
    for i in range(1, 200):
        t.observe(LAG_LOW_S / 2, now=i * HOLD_S, sending=t.cap)
    assert t.cap == 4000.0


def test_a_lag_between_the_thresholds_holds_the_cap() -> None:
    t = IntakeThrottle(ceiling=4000.0, floor=1000.0)
    t.observe(1.0, now=0.0, sending=2000.0)
    held = t.cap
    t.observe((LAG_LOW_S + LAG_HIGH_S) / 2, now=10.0, sending=held)
    assert t.cap == held


def test_a_floor_above_the_ceiling_is_the_ceiling() -> None:
    t = IntakeThrottle(ceiling=500.0, floor=1000.0)
    t.observe(5.0, now=0.0, sending=500.0)
    assert t.cap == 500.0
