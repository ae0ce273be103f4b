"""The walking-controller adapters: what each controller kind sends, checked on a recording port."""

from __future__ import annotations

import pytest

from conductor.run.walking import CallResult, WalkCommand, footstep_plan, send_reset, send_stop, send_walk
from robot_config.schema import ControllerSpec


class RecordingPort:
    """A CommandPort that logs every call and answers with `answer`."""

    def __init__(self, answer: CallResult = CallResult(True, "ok")) -> None:
        self.calls: list[tuple] = []
        self.answer = answer

    def call_trigger(self, service, timeout):
        self.calls.append(("trigger", service))
        return self.answer

    def set_parameters(self, node, values, timeout):
        self.calls.append(("params", node, dict(values)))
        return self.answer

    def publish_path(self, topic, frame_id, poses, timeout):
        self.calls.append(("path", topic, list(poses)))
        return self.answer


COMMAND = WalkCommand(nsteps=3, step_length=0.25, step_time=1.1)


def test_footstep_plan_alternates_feet_one_step_length_apart() -> None:
    plan = footstep_plan(COMMAND, step_width=0.2)
    assert [(f.x, f.y, f.side) for f in plan] == [(0.25, -0.1, "right"), (0.5, 0.1, "left"), (0.75, -0.1, "right")]
    assert footstep_plan(COMMAND, 0.2, first="left")[0].side == "left"
    with pytest.raises(ValueError, match="at least one step"):
        footstep_plan(WalkCommand(0, 0.2, 1.0), 0.2)


def test_walk_steps_sets_parameters_then_starts() -> None:
    port = RecordingPort()
    result = send_walk(port, ControllerSpec(kind="walk_steps"), COMMAND, 1.0)
    assert result.success
    assert port.calls == [("params", "/walking_controller", {"nsteps": 3, "step_length": 0.25, "step_time": 1.1}),
                          ("trigger", "/walking_controller/start")]


def test_walk_steps_does_not_start_when_the_parameters_fail() -> None:
    port = RecordingPort(CallResult(False, "nsteps out of range"))
    result = send_walk(port, ControllerSpec(kind="walk_steps"), COMMAND, 1.0)
    assert not result.success and "nsteps out of range" in result.message
    assert [c[0] for c in port.calls] == ["params"]


def test_footsteps_publishes_the_plan_and_manual_sends_nothing() -> None:
    port = RecordingPort()
    send_walk(port, ControllerSpec(kind="footsteps", step_width=0.1), COMMAND, 1.0)
    [(kind, topic, poses)] = port.calls
    assert kind == "path" and topic == "/walking_controller/footsteps"
    assert [p[3] for p in poses] == ["right", "left", "right"] and poses[1][1] == pytest.approx(0.05)
    manual = RecordingPort()
    assert send_walk(manual, ControllerSpec(kind="manual"), COMMAND, 1.0).success
    assert manual.calls == []


def test_stop_and_reset_services() -> None:
    port = RecordingPort()
    send_stop(port, ControllerSpec(kind="manual"), 1.0)
    send_reset(port, ControllerSpec(kind="walk_steps"), 1.0)
    assert port.calls == [("trigger", "/walking_controller/stop"), ("trigger", "/walking_controller/reset")]
    none = RecordingPort()
    assert send_reset(none, ControllerSpec(kind="walk_steps", reset_service=None), 1.0).success
    assert none.calls == []


class SlowPort(RecordingPort):
    """Answers nothing `silent` times (no reply in time), then succeeds."""

    def __init__(self, silent: int) -> None:
        super().__init__()
        self.silent = silent

    def set_parameters(self, node, values, timeout):
        self.calls.append(("params", node, dict(values)))
        if self.silent:
            self.silent -= 1
            return CallResult(False, "service /c/set_parameters did not answer within 10 s", answered=False,
                              timed_out=True)
        return CallResult(True, "parameters set")


def test_unanswered_parameters_are_set_again_and_a_slow_answer_says_so(monkeypatch) -> None:
    from conductor.run import walking

    clock = iter([0.0, 8.2, 8.2, 8.3])
    monkeypatch.setattr(walking.time, "monotonic", lambda: next(clock))
    port = SlowPort(silent=2)
    result = send_walk(port, ControllerSpec(kind="walk_steps"), COMMAND, timeout=10.0)
    assert result.success and [c[0] for c in port.calls] == ["params", "params", "params", "trigger"]
    assert result.attempts == 3 and result.slow
    assert result.described().startswith("the robot is slow to answer (8.3 s, 3 tries): ")


def test_parameters_that_never_get_an_answer_fail_after_three_tries_and_a_refusal_at_once() -> None:
    port = SlowPort(silent=5)
    result = send_walk(port, ControllerSpec(kind="walk_steps"), COMMAND, timeout=0.01)
    assert not result.success and not result.answered and len(port.calls) == 3
    assert "setting the walk parameters failed" in result.message and "did not answer" in result.message
    refusing = RecordingPort(CallResult(False, "refused: step too long"))
    result = send_walk(refusing, ControllerSpec(kind="walk_steps"), COMMAND, timeout=0.01)
    assert not result.success and len(refusing.calls) == 1 and "refused: step too long" in result.message
    absent = RecordingPort(CallResult(False, "service /c/set_parameters not available", answered=False))
    result = send_walk(absent, ControllerSpec(kind="walk_steps"), COMMAND, timeout=0.01)
    assert not result.success and len(absent.calls) == 1  # no server is not a slow server
