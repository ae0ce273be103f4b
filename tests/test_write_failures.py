"""Write failures end the trial at once and lose nothing else: a full disk under the recorder, a bounded
recorder queue, the free-space pre-flight, recovery on a full disk, a failed plan (issue 15 item 1).

The full-disk cases mount a small tmpfs, which needs root (as in CI); elsewhere they are skipped, saying so.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from conductor.run.autopilot import Autopilot
from conductor.run.disk_space import expected_bag_bytes, space_problem
from conductor.run.preflight_problem import ProblemKind
from conductor.run.protocol import Outcome
from conductor.run.recorder import RecordedTopic, TrialRecorder
from conductor.run.recovery import RecoveryError, find_unclosed_bags, recover_bag
from conductor.run.session import SessionRunner
from conductor.run.session_events import Fault, StopSent
from db.store import Store
from tests.fake_link import FakeLink, sample_bytes
from tests.small_disk import mounted_tmpfs
from tests.test_session import short_config
from tests.waiting import wait_until

WRENCH = "geometry_msgs/msg/WrenchStamped"


@pytest.fixture
def small_disk(tmp_path: Path):
    """A 16 MB tmpfs (root only), unmounted afterwards."""
    with mounted_tmpfs(tmp_path, "16m") as mount:
        yield mount


def fill(disk: Path, leave: int) -> None:
    """Fill `disk` until `leave` bytes are free."""
    free = shutil.disk_usage(disk).free
    with (disk / "ballast").open("ab") as fh:
        fh.write(b"\0" * max(0, free - leave))


def walking_runner(tmp_path: Path, rate: float = 200.0) -> tuple[SessionRunner, FakeLink, list]:
    """An open runner whose first trial is walking (until stopped) on a fake link, and the events it emits."""
    loaded = short_config(tmp_path)
    link = FakeLink(loaded.config, ["long"], rate=rate)
    runner = SessionRunner(loaded, "op", link=link)
    seen: list = []
    runner.subscribe(seen.append)
    runner.open()
    wait_until(lambda: runner.preflight().ok)
    runner.start_trial().result(timeout=10)
    wait_until(lambda: link.calls.count("start") == 1)
    return runner, link, seen


def test_a_queue_that_fills_stops_the_recording_once_and_drops_the_rest(tmp_path: Path) -> None:
    failures = []
    recorder = TrialRecorder(tmp_path / "bag", [RecordedTopic("/w", WRENCH)], {}, max_queued=10,
                             on_error=failures.append)  # never opened: nothing takes from the queue
    for i in range(25):
        recorder.put("/w", i, b"x")
    assert [f.cause for f in failures] == ["the recorder fell behind"]
    assert recorder.dropped == 25 - 10 and recorder._queue.qsize() == 0


def test_disk_full_during_a_trial_stops_the_robot_and_records_it_aborted(small_disk: Path, tmp_path: Path,
                                                                         monkeypatch) -> None:
    monkeypatch.setenv("I3SA_DATA_DIR", str(small_disk))
    monkeypatch.setenv("I3SA_DATABASE_URL", f"sqlite:///{tmp_path / 'i3sa.db'}")  # the records' own disk
    runner, link, seen = walking_runner(tmp_path, rate=1000.0)
    try:
        fill(small_disk, 0)
        wait_until(lambda: any(isinstance(e, Fault) and e.fault == "recorder" for e in seen), 15)
        wait_until(lambda: runner.phase.value == "awaiting_reset", 15)
    finally:
        runner.close()
    [fault] = [e for e in seen if isinstance(e, Fault) and e.fault == "recorder"]
    assert fault.message.startswith("disk full: trial 1 recorded up to ") and "records are intact" in fault.message
    assert fault.stop_sent and link.stopped.is_set()
    assert any(isinstance(e, StopSent) and e.success and "disk full" in e.reason for e in seen)
    store = Store.open()
    try:
        [trial] = store.trials(runner.session_id)
        assert (trial.outcome, trial.detected_outcome) == ("aborted", "aborted")
        assert any("disk full" in (e.payload or "") for e in store.events(runner.session_id, trial.id))
    finally:
        store.close()


def test_preflight_refuses_a_trial_without_room_for_twice_its_bag(small_disk: Path, tmp_path: Path,
                                                                 monkeypatch) -> None:
    monkeypatch.setenv("I3SA_DATA_DIR", str(small_disk))
    monkeypatch.setenv("I3SA_DATABASE_URL", f"sqlite:///{tmp_path / 'i3sa.db'}")
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["success"], rate=1000.0))
    runner.open()
    try:
        wait_until(lambda: runner.preflight().ok)
        fill(small_disk, 200_000)
        wait_until(lambda: bool(runner.preflight().unresolvable))
        report = runner.preflight()
        [problem] = report.unresolvable
        assert problem.kind is ProblemKind.DISK_SPACE and problem.text == report.space_problem
        assert problem.text.startswith("need ") and problem.text.endswith(f"MB free on {small_disk}")
        assert "for trial 1 at 0.20 (2 × the expected bag of " in problem.text
    finally:
        runner.close()


def test_the_space_needed_is_twice_the_topics_rates_times_their_sizes() -> None:
    need = expected_bag_bytes([(1000.0, 100), (500.0, 0)], duration_s=10.0)
    assert need == int((1000 * 100 + 500 * 512) * 20.0)
    assert space_problem(2 * need, need, Path("/data")) is None
    assert space_problem(29_400_000, 29_000_000, Path("/data"), "trial 1 at 0.20") == (
        "need 58.0 MB free for trial 1 at 0.20 (2 × the expected bag of 29.0 MB), 29.4 MB free on /data")


def test_recovery_on_a_full_disk_reports_and_leaves_the_recording_as_it_was(small_disk: Path) -> None:
    from conductor.run.bag_writer import FlushingWriter, typestore

    bag = small_disk / "sessions" / "s1" / "0.20" / "1"
    writer = FlushingWriter(bag, "none")
    writer.open()
    wrench = writer.add_connection("/left_ankle_ft", WRENCH, typestore=typestore())
    data = sample_bytes(WRENCH)
    for i in range(8000):
        writer.write(wrench, 10 + i, data)
        if i % 1000 == 999:
            writer.flush_chunk()
    writer.storage.bio.close()  # the process died: no summary, no footer
    before = {p.name: p.read_bytes() for p in bag.iterdir()}
    fill(small_disk, 0)
    with pytest.raises(RecoveryError, match="cannot recover the unfinished recording .*disk full"):
        recover_bag(bag)
    assert {p.name: p.read_bytes() for p in bag.iterdir()} == before
    assert find_unclosed_bags(small_disk) == [bag]
    (small_disk / "ballast").unlink()
    assert recover_bag(bag).counts["/left_ankle_ft"] == 8000


def test_a_failed_plan_is_recorded_aborted_and_says_so(tmp_path: Path, data_dir: Path) -> None:
    loaded = short_config(tmp_path)
    runner = SessionRunner(loaded, "op", link=FakeLink(loaded.config, ["unplannable"] * 3))
    seen = []
    runner.subscribe(seen.append)
    pilot = Autopilot(runner, out=lambda _line: None)
    runner.open()
    try:
        assert not pilot.run() and pilot.gave_up
    finally:
        runner.close()
    faults = [e for e in seen if isinstance(e, Fault)]
    assert [f.fault for f in faults] == ["plan_failed"] * 3 and "could not plan the walk" in faults[0].message
    store = Store.open()
    try:
        trials = store.trials(runner.session_id)  # a robot that never walked needs no reset: the next is set up
        assert [t.outcome for t in trials] == [Outcome.ABORTED.value] * 3 + [None] and trials[-1].state == "ready"
    finally:
        store.close()


def test_a_failed_database_write_stops_the_robot_and_halts_the_runner(small_disk: Path, tmp_path: Path,
                                                                       monkeypatch) -> None:
    monkeypatch.setenv("I3SA_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.setenv("I3SA_DATABASE_URL", f"sqlite:///{small_disk / 'i3sa.db'}")
    runner, link, seen = walking_runner(tmp_path)
    try:
        bag = runner.current.bag_path
        fill(small_disk, 0)
        with pytest.raises(Exception, match="full"):
            runner.note("tether touched the arm").result(timeout=10)
        wait_until(lambda: runner.phase.value == "halted")
        with pytest.raises(Exception, match="database write failed"):
            runner.confirm_reset().result(timeout=10)
    finally:
        runner.close()
    [fault] = [e for e in seen if isinstance(e, Fault) and e.fault == "database"]
    assert fault.stop_sent and link.stopped.is_set()
    assert "trial 1 recorded up to" in fault.message and "records committed before are intact" in fault.message
    assert not find_unclosed_bags(tmp_path / "data"), "the bag is closed, with its outcome"
    assert (bag / "metadata.yaml").read_text().count("aborted") >= 1
