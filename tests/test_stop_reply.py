"""A stop that starts a walk is a failed stop: judged by its reply's words and by the robot's status (pure)."""

from __future__ import annotations

import pytest

from conductor.run.stop_reply import judge_stop, walk_begun, walk_in_reply
from conductor.run.walking import CallResult

STARTS = ["planning 10 steps of 0.200 m at 1.00 s (ratio 0.233, trial 3)", "walking 4 steps",
          "Started walking: 12 footsteps queued", "executing 1 step"]
STOPS = ["stopping at stamp 123: the step under way is finished, then at rest (re-planned from stamp 456)",
         "not walking (idle)", "stopped: the walk being planned was cancelled, standing (idle)",
         "stopping: walking 1 more step, then at rest", "already stopping: at rest from stamp 99", "ok", "",
         "stopping at stamp 5: already on the last step"]


@pytest.mark.parametrize("reply", STARTS)
def test_a_reply_that_reports_a_walk_is_a_failed_stop_naming_the_service(reply: str) -> None:
    assert walk_in_reply(reply)
    judged = judge_stop(CallResult(True, reply), "/walking_controller/start")
    assert not judged.success and judged.started_walk
    assert judged.message.startswith("STOP FAILED: the stop service /walking_controller/start started a walk")
    assert repr(reply) in judged.message and "emergency stop" in judged.message


@pytest.mark.parametrize("reply", STOPS)
def test_a_stops_reply_is_left_as_the_robot_gave_it(reply: str) -> None:
    assert walk_in_reply(reply) is None
    assert judge_stop(CallResult(True, reply), "/stop") == CallResult(True, reply)


def test_a_status_gone_from_rest_to_a_walk_fails_the_stop_whatever_its_reply() -> None:
    judged = judge_stop(CallResult(True, "ok"), "/stop", before="idle", after="planning")
    assert not judged.success and judged.started_walk and "the robot was idle and reports planning" in judged.message
    for before, after in (("walking", "walking"), ("idle", "idle"), ("done", None), (None, "walking")):
        assert not walk_begun(before, after)
        assert judge_stop(CallResult(True, "ok"), "/stop", before, after).success


def test_a_refused_stop_stays_a_refusal() -> None:
    refused = CallResult(False, "refused: the robot is walking (call stop first)")
    assert judge_stop(refused, "/start", "idle", "walking") == refused
