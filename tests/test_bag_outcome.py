"""Every bag carries its trial's outcome: custom data written at close, a final `outcome` event, recovery, resume.

The session runner on the in-process fake link (real recorder, real bags, real SQLite); the bags are read back
with the analysis side's own reader and rules (`recording_meta`, `stated_in_recording`).
"""

from __future__ import annotations

from pathlib import Path

from analysis.outcomes import stated_in_recording
from analysis.sources.bag import recording_meta
from conductor.run.autopilot import Autopilot
from conductor.run.protocol import Outcome
from conductor.run.recorder import RecordedTopic, TrialRecorder, stamp_closed_bag
from conductor.run.recovery import recover_all
from conductor.run.session import Phase, SessionRunner
from db.store import Store
from tests.fake_link import FakeLink
from tests.test_session import short_config
from tests.waiting import wait_until


def stated(bag: Path):
    return stated_in_recording(recording_meta(bag))


def test_each_bag_states_the_outcome_the_database_holds(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success", "success", "success", "success", "fall"])
    runner = SessionRunner(loaded, "op", link=link)
    pilot = Autopilot(runner, out=lambda _line: None)
    runner.open()
    assert pilot.run()
    runner.close()
    store = Store.open()
    trials = store.trials(runner.session_id)
    store.close()
    assert [t.outcome for t in trials] == ["success"] * 4 + ["fall"]
    for trial in trials:
        meta = recording_meta(trial.bag_path)
        outcome, notes = stated_in_recording(meta)
        assert (outcome.outcome, outcome.source, notes) == (trial.outcome, "events", ())
        assert meta["outcome"] == trial.outcome and meta["detected_outcome"] == trial.detected_outcome
    fall = recording_meta(trials[-1].bag_path)
    # the live monitor's fall finding, in seconds from the start of the recording
    assert 0.0 < float(fall["tipping_time"]) < 10.0
    assert stated(trials[-1].bag_path)[0].tipping_time == float(fall["tipping_time"])
    assert recording_meta(trials[0].bag_path)["tipping_time"] == ""


def test_invalid_reason_and_notes_are_in_the_bag(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"])
    link._walk = lambda result: None  # walks until stopped
    runner = SessionRunner(loaded, "op", link=link)
    runner.open()
    try:
        assert runner.wait_until_ready(5).ok
        runner.start_trial().result(5)
        runner.stop("operator key").result(5)
        wait_until(lambda: runner.phase is Phase.ENDED)
        runner.enter_outcome(Outcome.INVALID, reason="tether caught", note="retry with the tether taped").result(5)
        bag = runner.current.bag_path
    finally:
        runner.close()
    said, _ = stated(bag)
    assert (said.outcome, said.reason, said.notes) == ("invalid", "tether caught", "retry with the tether taped")
    meta = recording_meta(bag)
    assert (meta["invalid_reason"], meta["notes"]) == ("tether caught", "retry with the tether taped")
    assert meta["detected_outcome"] == "aborted"


def test_an_outcome_entered_after_the_bag_closed_reaches_its_metadata(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["success"])
    link._walk = lambda result: None
    runner = SessionRunner(loaded, "op", link=link)
    runner.open()
    assert runner.wait_until_ready(5).ok
    runner.start_trial().result(5)
    runner.stop("signal")
    runner.close()  # the bag is closed; the trial waits for its outcome
    store = Store.open()
    [trial] = store.trials(runner.session_id)
    store.close()
    assert stated(trial.bag_path)[0] is None
    resumed = SessionRunner(loaded, "op", session_id=runner.session_id, link=FakeLink(loaded.config, []))
    resumed.open()
    try:
        resumed.enter_outcome(Outcome.ABORTED, note="stopped by the operator").result(5)
    finally:
        resumed.close()
    said, _ = stated(trial.bag_path)
    assert (said.outcome, said.source, said.notes) == ("aborted", "custom_data", "stopped by the operator")
    assert not stamp_closed_bag(tmp_path / "no-bag", {"outcome": "fall"})


def unclosed_bag(bag: Path, session_id: str) -> None:
    recorder = TrialRecorder(bag, [RecordedTopic("/base_imu", "sensor_msgs/msg/Imu")], {"session": session_id},
                             flush_period=0.05)
    recorder.open()
    recorder.flush_period = 3600
    assert recorder.flush()  # the recording_started annotation is on disk, nothing more will be


def test_recovered_bags_get_interrupted_or_the_outcome_the_database_holds(tmp_path: Path, data_dir: Path) -> None:
    store = Store.open()
    robot = store.robot_for_config("r", "text", "p", 0.8, 70.0)
    session = store.create_session(robot.id, "op")
    bags = {name: data_dir / "sessions" / session.id / "0.20" / name for name in ("1", "2", "3")}
    rows = {}
    for k, (name, bag) in enumerate(bags.items()):
        rows[name] = store.create_trial(session.id, level_index=0, ratio=0.2, step_length=0.17, step_count=24,
                                        step_time=1.0, attempt=k + 1, trial_number=k + 1, bag_path=str(bag))
        unclosed_bag(bag, session.id)
    store.update_trial(rows["1"].id, state="recording")  # cut while walking
    store.update_trial(rows["2"].id, state="outcome", outcome="success", detected_outcome="success", notes="ok")
    store.update_trial(rows["3"].id, state="ended", detected_outcome="fall")  # awaiting the operator's word
    recovered = recover_all(data_dir, store)
    assert len(recovered) == 3
    assert store.get_trial(rows["1"].id).outcome == "interrupted"
    store.close()
    first, second, third = (stated(bags[n]) for n in ("1", "2", "3"))
    assert (first[0].outcome, first[0].source) == ("interrupted", "events")
    assert (second[0].outcome, second[0].source, second[0].notes) == ("success", "events", "ok")
    # not settled yet: interrupted in the metadata only, so that the operator's outcome can still replace it
    assert (third[0].outcome, third[0].source) == ("interrupted", "custom_data")
    assert stamp_closed_bag(bags["3"], {"outcome": "fall", "notes": "confirmed"})
    assert (stated(bags["3"])[0].outcome, stated(bags["3"])[0].notes) == ("fall", "confirmed")
