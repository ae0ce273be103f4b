"""Where a stop takes effect and what the sim says the robot will do (`sim.stopping`, no ROS)."""

from __future__ import annotations

from dataclasses import dataclass

from sim.stopping import StopKind, stop_point
from sim.streamer import Segment
from sim.trajectory import Trial

RATE = 1000.0
MARGIN = 0.1


@dataclass(frozen=True, eq=False)
class _Trial:
    """The parts of a Trial a stop looks at: length, plan, how it ends and where its fall begins."""

    n: int
    final_status: str = "done"
    fall_start: float | None = None
    plan: object | None = "plan"

    falling_by = Trial.falling_by

    def __len__(self) -> int:
        return self.n


def test_a_walk_with_steps_left_is_re_planned_a_margin_ahead():
    seg = Segment(_Trial(10_000), 500)
    point = stop_point(seg, 2_500, RATE, MARGIN, halting=False)
    assert point.kind is StopKind.REPLAN
    assert point.t_stop == 2.0 + MARGIN
    assert point.g_stop == 500 + 2_100


def test_a_robot_falling_before_the_stop_takes_effect_is_not_re_planned():
    """The fall begins at 3 s; a stop asked at 2.95 s would take effect at 3.05 s: too late."""
    seg = Segment(_Trial(10_000, final_status="fallen", fall_start=3.0), 0)
    point = stop_point(seg, 2_950, RATE, MARGIN, halting=False)
    assert point.kind is StopKind.FALLING
    assert point.g_fall == 3_000
    assert stop_point(seg, 2_850, RATE, MARGIN, halting=False).kind is StopKind.REPLAN


def test_a_walk_already_re_planned_by_a_stop_is_not_planned_again():
    seg = Segment(_Trial(10_000), 0)
    assert stop_point(seg, 1_000, RATE, MARGIN, halting=True).kind is StopKind.HALTING


def test_a_fall_within_a_stops_re_plan_is_still_a_fall():
    seg = Segment(_Trial(10_000, final_status="fallen", fall_start=1.0), 0)
    assert stop_point(seg, 1_000, RATE, MARGIN, halting=True).kind is StopKind.FALLING


def test_the_last_step_and_a_trial_without_a_plan_end_by_themselves():
    assert stop_point(Segment(_Trial(1_000), 0), 950, RATE, MARGIN, halting=False).kind is StopKind.LAST_STEP
    no_plan = Segment(_Trial(10_000, plan=None), 0)
    assert stop_point(no_plan, 100, RATE, MARGIN, halting=False).kind is StopKind.LAST_STEP
