"""The stop line: every attempt reported as the robot answered it, retried until confirmed, acknowledged or closed."""

from __future__ import annotations

import queue
import threading

from conductor.run.stop_line import StopLine, unconfirmed_message
from conductor.run.walking import CallResult


def scripted(*answers: bool):
    """A send function answering as scripted, then always confirming."""
    remaining = list(answers)
    calls = []

    def send() -> CallResult:
        calls.append(1)
        ok = remaining.pop(0) if remaining else True
        return CallResult(ok, "stopping" if ok else "service /stop did not answer within 1 s")

    return send, calls


def reports() -> tuple[queue.Queue, callable]:
    q: queue.Queue = queue.Queue()
    return q, q.put


def test_a_confirmed_stop_is_one_final_attempt() -> None:
    send, calls = scripted(True)
    q, report = reports()
    line = StopLine(send, report, retry_period=0.01)
    assert line.request("operator").result(5).success
    attempt = q.get(timeout=5)
    assert (attempt.attempt, attempt.success, attempt.final) == (1, True, True)
    line.close(5)
    assert len(calls) == 1 and not line.unconfirmed


def test_an_unconfirmed_stop_is_retried_until_the_robot_confirms() -> None:
    send, calls = scripted(False, False, True)
    q, report = reports()
    line = StopLine(send, report, retry_period=0.01)
    first = line.request("link lost").result(5)
    assert not first.success  # the first answer is what the robot said, never a guess
    got = [q.get(timeout=5) for _ in range(3)]
    assert [(a.attempt, a.success, a.final) for a in got] == [(1, False, False), (2, False, False), (3, True, True)]
    line.close(5)
    assert len(calls) == 3


def test_acknowledging_the_emergency_stop_ends_the_retries() -> None:
    stop_answering = threading.Event()

    def send() -> CallResult:
        stop_answering.set()
        return CallResult(False, "not available")

    q, report = reports()
    line = StopLine(send, report, retry_period=0.01)
    line.request("fall")
    assert stop_answering.wait(5)
    assert line.unconfirmed
    line.acknowledge()
    attempt = q.get(timeout=5)
    while not attempt.final:
        attempt = q.get(timeout=5)
    assert not attempt.success and not attempt.called and "emergency stop" in attempt.message
    line.close(5)
    assert not line.unconfirmed


def test_closing_ends_the_retries_with_a_final_report() -> None:
    q, report = reports()
    line = StopLine(lambda: CallResult(False, "not available"), report, retry_period=0.01)
    line.request("quit")
    assert not q.get(timeout=5).success
    line.close(5)
    attempt = q.get(timeout=5)
    while not attempt.final:
        attempt = q.get(timeout=5)
    assert not attempt.success and "closed before the robot answered" in attempt.message and not line.unconfirmed


def test_a_send_that_raises_is_an_unconfirmed_stop() -> None:
    def send() -> CallResult:
        raise RuntimeError("link not started")

    q, report = reports()
    line = StopLine(send, report, retry_period=0.01)
    result = line.request("quit").result(5)
    assert not result.success and "RuntimeError: link not started" in result.message
    line.close(5)


def test_the_unconfirmed_message_says_what_to_do() -> None:
    text = unconfirmed_message("service /walking_controller/stop did not answer within 1 s", 1.0)
    assert text.startswith("STOP NOT CONFIRMED") and "emergency stop" in text and "sent" not in text


def test_a_request_settled_by_another_calls_confirmation_says_so_without_a_call_of_its_own() -> None:
    """The first request's retry is confirmed; the second (whose own calls go unanswered) ends confirmed,
    reported as not its own call (a fault is raised only for a call the robot did not answer)."""
    first_thread: list[threading.Thread] = []
    calls: dict[threading.Thread, int] = {}
    second_failed, first_confirmed = threading.Event(), threading.Event()

    def send() -> CallResult:
        me = threading.current_thread()
        first_thread[:] = first_thread or [me]
        calls[me] = calls.get(me, 0) + 1
        if me is first_thread[0] and calls[me] > 1:
            assert second_failed.wait(5)
            first_confirmed.set()
            return CallResult(True, "stopping")
        if me is not first_thread[0] and calls[me] > 1:
            assert first_confirmed.wait(5)
        return CallResult(False, "did not answer")

    q, report = reports()
    line = StopLine(send, report, retry_period=0.05)
    line.request("link lost")
    assert not q.get(timeout=5).success
    line.request("fall")
    seen = [q.get(timeout=5)]
    assert seen[0].reason == "fall" and not seen[0].success and seen[0].called
    second_failed.set()
    while not any(a.final and a.reason == "fall" for a in seen):
        seen.append(q.get(timeout=5))
    [ended] = [a for a in seen if a.final and a.reason == "fall"]
    assert (ended.success, ended.called, ended.message) == (True, False, "the robot confirmed a later stop call")
    line.close(5)
    assert not line.unconfirmed


def test_a_stop_that_started_a_walk_is_not_retried_and_the_line_calls_that_service_no_more() -> None:
    calls = []

    def send() -> CallResult:
        calls.append(1)
        return CallResult(False, "STOP FAILED: the stop service /start started a walk", started_walk=True)

    q, report = reports()
    line = StopLine(send, report, retry_period=0.01)
    first = line.request("conductor closed").result(5)
    assert not first.success and first.started_walk
    attempt = q.get(timeout=5)
    assert (attempt.success, attempt.final, attempt.starts_walks, attempt.called) == (False, True, True, True)
    assert line.distrusted.startswith("STOP FAILED") and line.unconfirmed
    later = line.request("fall detected").result(5)  # reported failed at once, never sent
    assert not later.success and later.message.startswith("not sent: STOP FAILED")
    refused = q.get(timeout=5)
    assert (refused.called, refused.starts_walks, refused.final) == (False, True, True)
    line.acknowledge()  # the operator used the robot's emergency stop
    assert not line.unconfirmed
    line.close(5)
    assert len(calls) == 1
