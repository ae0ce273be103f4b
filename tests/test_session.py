"""The session runner driven end to end on an in-process fake link: lifecycle, records, faults and resume."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from conductor.run.autopilot import Autopilot
from conductor.run.bag_writer import typestore
from conductor.run.liveness import classify_gap
from conductor.run.protocol import Outcome
from conductor.run.recorder import EVENTS_TOPIC, RecordedTopic, TrialRecorder
from conductor.run.session import Phase, RunnerError, SessionRunner
from conductor.run.session_events import Fault, OutcomeRecorded, StopSent, TrialEnded
from db.store import Store
from robot_config.loader import parse_robot_config
from tests.fake_link import FakeLink
from tests.waiting import wait_until

REPO = Path(__file__).resolve().parent.parent


def short_config(tmp_path: Path, max_ratio: float = 0.30):
    """sim-reemc with a 0.6 m walk and three levels (0.20, 0.25, 0.30), written to tmp_path."""
    text = (REPO / "configs" / "robots" / "sim-reemc.yaml").read_text()
    text = text.replace("file: models/sim_biped.urdf", f"file: {REPO / 'configs/robots/models/sim_biped.urdf'}")
    text = text.replace("  max_ratio: 0.60", f"  max_ratio: {max_ratio}\n  distance: 0.6")
    path = tmp_path / "short.yaml"
    path.write_text(text)
    return parse_robot_config(text, path)


def bag_events(bag: Path) -> list[dict]:
    with AnyReader([bag], default_typestore=typestore()) as reader:
        return [json.loads(reader.deserialize(raw, c.msgtype).data)
                for c, _t, raw in reader.messages() if c.topic == EVENTS_TOPIC]


def test_autopilot_runs_the_protocol_to_the_first_failed_level(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"] * 4 + ["fall"])
    runner = SessionRunner(loaded, "op", link=link)
    pilot = Autopilot(runner, out=lambda _line: None)
    runner.open()
    assert pilot.run()
    assert link.sinks == []  # every trial's recorder sink was removed (else later bags hold repeats)
    store = Store.open()
    trials = store.trials(runner.session_id)
    runner.close()
    assert [(t.ratio, t.attempt, t.trial_number, t.outcome) for t in trials] == [
        (0.2, 1, 1, "success"), (0.2, 2, 2, "success"), (0.2, 3, 3, "success"),
        (0.25, 1, 1, "success"), (0.25, 2, 2, "fall")]
    session = store.get_session(runner.session_id)
    assert session.state == "concluded" and session.highest_ratio == 0.2 and session.ended_ratio == 0.25
    assert link.calls.count("start") == 5 and "stop" in link.calls
    assert [t.state for t in trials] == ["reset"] * 4 + ["outcome"]
    for trial in trials:
        assert trial.detected_outcome == trial.outcome
        kinds = [e["kind"] for e in bag_events(Path(trial.bag_path))]
        assert kinds[:3] == ["recording_started", "trial_started", "command_sent"]
        assert kinds[-3:] == ["trial_ended", "outcome", "recording_summary"]
    assert "fall_detected" in [e["kind"] for e in bag_events(Path(trials[-1].bag_path))]
    store.close()


def test_calls_that_do_not_fit_the_phase_are_refused(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["success"]))
    runner.open()
    try:
        with pytest.raises(RunnerError, match="expected ended"):
            runner.enter_outcome(Outcome.SUCCESS).result(5)
        with pytest.raises(RunnerError, match="expected awaiting_reset"):
            runner.confirm_reset().result(5)
    finally:
        runner.close()


def test_operator_stop_ends_the_trial_and_invalid_is_repeated(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success", "success"])
    link._walk = lambda result: None  # the robot walks forever until stopped
    runner = SessionRunner(loaded, "op", link=link)
    events = runner.event_queue()
    runner.open()
    try:
        assert runner.wait_until_ready(5).ok
        runner.start_trial().result(5)
        runner.stop("operator key").result(5)
        wait_until(lambda: runner.phase is Phase.ENDED, what="the trial ended")
        assert runner.detected is Outcome.ABORTED
        runner.enter_outcome(Outcome.INVALID, reason="tether caught", note="retry").result(5)
        runner.confirm_reset().result(5)
        assert runner.phase is Phase.READY
        assert (runner.current.attempt, runner.current.trial_number) == (1, 2)
        seen = []
        while not events.empty():
            seen.append(events.get())
        assert any(isinstance(e, StopSent) and e.reason == "operator key" for e in seen)
        assert any(isinstance(e, TrialEnded) and e.detected is Outcome.ABORTED and not e.recorded_by_runner
                   for e in seen)
    finally:
        runner.close()
    store = Store.open()
    [first, second] = store.trials(runner.session_id)
    assert (first.outcome, first.invalid_reason, first.notes, first.state) == ("invalid", "tether caught",
                                                                               "retry", "reset")
    assert second.state == "ready"
    store.close()


def test_link_loss_sends_stop_and_records_aborted(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["silent"])
    runner = SessionRunner(loaded, "op", link=link)
    events = runner.event_queue()
    runner.open()
    try:
        assert runner.wait_until_ready(5).ok
        runner.start_trial().result(5)
        wait_until(lambda: runner.phase is Phase.AWAITING_RESET, what="awaiting the reset")
        seen = []
        while not events.empty():
            seen.append(events.get())
        faults = [e for e in seen if isinstance(e, Fault)]
        assert faults and faults[0].fault == "link_lost"
        assert [e.recorded_by_runner for e in seen if isinstance(e, TrialEnded)] == [True]  # nobody is asked
        assert "stop" in link.calls
        assert runner.state.attempt == 1
        with pytest.raises(RunnerError, match="not stopped yet"):  # its last word was `walking`
            runner.confirm_reset().result(5)
        assert runner.phase is Phase.AWAITING_RESET
        link.silent = False  # the robot is back, at rest
        link._status("done")
        wait_until(lambda: not runner.stop_unconfirmed, what="the stop confirmed")  # the retried stop is answered
        runner.confirm_reset().result(5)
        assert runner.phase is Phase.READY
        assert (runner.current.attempt, runner.current.trial_number) == (1, 2)
    finally:
        runner.close()
    store = Store.open()
    [trial, _next] = store.trials(runner.session_id)
    assert trial.outcome == "aborted" and trial.detected_outcome == "aborted" and trial.state == "reset"
    kinds = [e.kind for e in store.events(runner.session_id, trial.id)]
    assert "link_lost_detected" in kinds and kinds[-1] == "reset_confirmed"
    assert "stop_unconfirmed" in kinds  # the silent robot could not confirm the stop, and the record says so
    store.close()


def test_the_cause_of_a_link_loss_is_recorded_and_published_with_the_aborted_trial(tmp_path: Path,
                                                                                   data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["silent"])
    runner = SessionRunner(loaded, "op", link=link)
    runner.open()
    try:
        assert runner.wait_until_ready(5).ok
        runner.start_trial().result(5)
        wait_until(lambda: runner.phase is Phase.AWAITING_RESET, what="awaiting the reset")
        aborted = runner.current.trial_id
        link.gaps = [classify_gap("/joint_states", 0.9, 0.85, 0.85)]  # the burst after the loss: a real pause
        wait_until(lambda: any('"link_loss_cause"' in t for t in link.published), what="the cause published")
    finally:
        runner.close()
    [text] = [t for t in link.published if '"link_loss_cause"' in t]
    body = json.loads(text)
    assert (body["trial_id"], body["cause"]) == (aborted, "robot_gap")
    assert body["topics"]["/joint_states"]["source_gap_s"] == pytest.approx(0.85)
    store = Store.open()
    [event] = [e for e in store.events(runner.session_id, aborted) if e.kind == "link_loss_cause"]
    assert json.loads(event.payload)["cause"] == "robot_gap"
    store.close()


def test_resume_after_a_crash_continues_at_the_same_level_and_attempt(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["success"] * 4))
    pilot = Autopilot(runner, out=lambda _line: None)
    runner.open()
    for _ in range(4):
        runner.wait_until_ready(5)
        runner.start_trial().result(5)
        wait_until(lambda: runner.phase is Phase.ENDED, what="the trial ended")
        pilot.runner.enter_outcome(runner.detected).result(5)
        runner.confirm_reset().result(5)
    session_id = runner.session_id
    crashed = runner.current
    runner.close()
    # what a crash in the middle of trial 5 leaves: the trial recording, its bag open and unclosed
    store = Store.open()
    store.update_trial(crashed.trial_id, state="recording")
    recorder = TrialRecorder(crashed.bag_path, [RecordedTopic("/base_imu", "sensor_msgs/msg/Imu")],
                             {"session": session_id}, flush_period=0.05)
    recorder.open()
    recorder.flush_period = 3600
    assert recorder.flush()
    store.close()

    resumed = SessionRunner(loaded, "op", session_id=session_id, link=FakeLink(loaded.config, ["success"]))
    opened = resumed.open()
    try:
        assert opened.resumed and opened.recovered == (str(crashed.bag_path),)
        assert resumed.phase is Phase.AWAITING_RESET
        resumed.confirm_reset().result(5)
        assert resumed.current.level == crashed.level
        assert resumed.current.attempt == crashed.attempt == 2
        assert resumed.current.trial_number == crashed.trial_number + 1
    finally:
        resumed.close()
    store = Store.open()
    assert store.get_trial(crashed.trial_id).outcome == "interrupted"
    assert (Path(str(crashed.bag_path) + ".broken")).is_dir()
    store.close()


def test_closing_after_a_stop_closes_the_bag_and_keeps_the_trial_for_its_outcome(tmp_path: Path,
                                                                                 data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"])
    link._walk = lambda result: None
    runner = SessionRunner(loaded, "op", link=link)
    runner.open()
    assert runner.wait_until_ready(5).ok
    runner.start_trial().result(5)
    runner.stop("signal")
    runner.close()
    store = Store.open()
    [trial] = store.trials(runner.session_id)
    store.close()
    assert (trial.state, trial.detected_outcome) == ("ended", "aborted")
    assert (Path(trial.bag_path) / "metadata.yaml").is_file()
    resumed = SessionRunner(loaded, "op", session_id=runner.session_id, link=FakeLink(loaded.config, []))
    resumed.open()
    try:
        assert resumed.phase is Phase.ENDED and resumed.detected is Outcome.ABORTED
        resumed.enter_outcome(Outcome.INVALID, reason="wrong start position").result(5)
        assert resumed.phase is Phase.AWAITING_RESET
    finally:
        resumed.close()


def test_a_bag_that_cannot_be_created_leaves_the_trial_ready(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["success"]))
    events = runner.event_queue()
    runner.open()
    try:
        assert runner.wait_until_ready(5).ok
        runner.current.bag_path.mkdir(parents=True)
        with pytest.raises(RunnerError, match="exists already"):
            runner.start_trial().result(5)
        assert runner.phase is Phase.READY
        faults = []
        while not events.empty():
            event = events.get()
            if isinstance(event, Fault):
                faults.append(event.fault)
        assert faults == ["recorder"]
    finally:
        runner.close()
    store = Store.open()
    [trial] = store.trials(runner.session_id)
    assert trial.state == "ready" and trial.started_at is None
    store.close()


def healthy_runner(tmp_path: Path, has_service) -> tuple[SessionRunner, FakeLink]:
    """An opened runner over a fake link whose topics are all healthy and whose services are `has_service`."""
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"])
    link.has_service = has_service
    runner = SessionRunner(loaded, "op", link=link)
    runner.open()
    try:
        wait_until(lambda: all(h.ok for h in link.health() if h.required), what="every required topic healthy")
    except AssertionError:
        runner.close()
        raise
    return runner, link


def test_a_failed_preflight_refuses_the_start_unless_overridden(tmp_path: Path, data_dir: Path) -> None:
    runner, link = healthy_runner(tmp_path, lambda name: False)
    try:
        report = runner.preflight()
        assert not report.ok and "start service" in report.problems[0]
        with pytest.raises(RunnerError, match="preflight failed"):
            runner.start_trial().result(5)
        runner.start_trial(override=True).result(5)
        wait_until(lambda: runner.phase is Phase.ENDED, what="the trial ended")
        assert runner.detected is Outcome.SUCCESS
    finally:
        runner.close()
    store = Store.open()
    [started] = [e for e in store.events(runner.session_id) if e.kind == "trial_started"]
    assert "start service" in json.loads(started.payload)["preflight_overridden"][0]
    store.close()


def test_preflight_refuses_a_robot_whose_stop_service_is_missing(tmp_path: Path, data_dir: Path) -> None:
    stop = short_config(tmp_path).config.controller.stop_service
    runner, _link = healthy_runner(tmp_path, lambda name: name != stop)
    try:
        report = runner.preflight()
        assert not report.ok
        assert [p for p in report.problems if "service" in p] == [
            f"the stop service {stop} is not available: the robot could not be stopped from here"]
        assert not report.controller_ok and stop in report.controller_detail
    finally:
        runner.close()


def test_the_preflight_screen_shows_the_runners_decision_and_nothing_else(tmp_path: Path, data_dir: Path) -> None:
    from conductor.tui.services.session_adapter import SessionAdapter

    stop = short_config(tmp_path).config.controller.stop_service
    runner, _link = healthy_runner(tmp_path, lambda name: name != stop)
    store = Store.open()
    try:
        view = SessionAdapter(runner, store, lambda message: None).preflight()
        report = runner.preflight()
        assert not report.ok and (view.ready, view.report.problems) == (report.ok, report.problems)
        assert view.report.topics and view.topics_ok, "every topic is healthy: only the stop service is missing"
        assert view.report.disk_path == str(runner.data_dir) and view.report.disk_free_bytes > 0
        (tmp_path / "2").mkdir()
        runner2, _ = healthy_runner(tmp_path / "2", lambda name: True)
        try:
            ready = SessionAdapter(runner2, store, lambda message: None).preflight()
            assert ready.ready and ready.checked and ready.report.controller_detail.startswith("walk_steps at ")
        finally:
            runner2.close()
    finally:
        store.close()
        runner.close()


def test_the_operators_override_is_logged_once_and_lets_every_trial_start(tmp_path: Path, data_dir: Path) -> None:
    runner, link = healthy_runner(tmp_path, lambda name: False)
    try:
        runner.override_preflight(["no start service"]).result(5)
        runner.start_trial().result(5)
        wait_until(lambda: runner.phase is Phase.ENDED, what="the trial ended")
    finally:
        runner.close()
    store = Store.open()
    overrides = [e for e in store.events(runner.session_id) if e.kind == "preflight_override"]
    assert [json.loads(e.payload) for e in overrides] == [{"problems": ["no start service"]}]
    assert sum('"preflight_override"' in text for text in link.published) == 1
    store.close()


def test_autopilot_gives_up_on_a_robot_that_keeps_refusing(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["refuse"] * 5)
    runner = SessionRunner(loaded, "op", link=link)
    lines: list[str] = []
    pilot = Autopilot(runner, out=lines.append)
    runner.open()
    try:
        assert not pilot.run()
        assert pilot.gave_up and lines[-1].startswith("giving up: 3 trials")
    finally:
        runner.close()
    store = Store.open()
    trials = store.trials(runner.session_id)  # the robot never moved: each next trial was set up without a reset
    assert [t.outcome for t in trials] == ["aborted"] * 3 + [None] and trials[-1].state == "ready"
    store.close()


def drain(events) -> list:
    """Every event queued so far."""
    out = []
    while not events.empty():
        out.append(events.get_nowait())
    return out


def test_a_start_that_never_moved_the_robot_needs_no_lift_reset(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["refuse", "success"])
    runner = SessionRunner(loaded, "op", link=link)
    events = runner.event_queue()
    runner.open()
    try:
        runner.start_trial(override=True).result(10)
        wait_until(lambda: runner.phase is Phase.READY and runner.current.trial_number == 2, what="the next trial")
        recorded = [e for e in drain(events) if isinstance(e, OutcomeRecorded)]
        assert [(e.outcome, e.reset_needed) for e in recorded] == [(Outcome.ABORTED, False)]
        assert "reset" not in link.calls
    finally:
        runner.close()
    store = Store.open()
    [first, second] = store.trials(runner.session_id)
    assert (first.outcome, first.state) == ("aborted", "reset") and second.state == "ready"
    assert "reset_not_needed" in [e.kind for e in store.events(runner.session_id)]
    store.close()


def test_the_operator_stopping_a_walk_the_robot_reported_done_proposes_success(tmp_path: Path,
                                                                               data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["long"])
    runner = SessionRunner(loaded, "op", link=link)
    events = runner.event_queue()
    runner.open()
    try:
        runner.start_trial(override=True).result(10)
        wait_until(lambda: link.controller_status == "walking", what="the robot walking")
        runner._running.monitor.finished = object()  # a lagging conductor: the monitor's own finding not yet made
        link._status("done")  # the robot says its walk is done
        runner.stop("operator stop key")
        seen: list = []  # the phase turns ENDED just before the TrialEnded event is queued: wait for the event

        def trial_ended() -> list:
            seen.extend(e for e in drain(events) if isinstance(e, TrialEnded))
            return seen

        [ended] = wait_until(trial_ended, what="the trial's end")
        assert runner.phase is Phase.ENDED
        assert ended.detected is Outcome.SUCCESS and "after the robot reported its walk done" in ended.reason
    finally:
        runner.close()


def test_what_exists_when_a_session_opens_is_kept_out_of_the_garbage_collectors_walk(tmp_path: Path,
                                                                                     data_dir: Path) -> None:
    """A full collection walks every tracked object under the GIL (40-90 ms in a conductor, measured): the
    model, the engine and rclpy, made before the session opens, must not be walked again."""
    import gc

    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["success"]))
    made_before = [runner]
    gc.unfreeze()
    assert any(o is made_before for o in gc.get_objects())
    try:
        runner.open()
        assert not any(o is made_before for o in gc.get_objects()), "still walked by every full collection"
    finally:
        runner.close()
        gc.unfreeze()
