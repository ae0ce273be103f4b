"""`i3sa run --headless --auto` against `i3sa sim` in separate processes: a whole protocol, crashes, link loss, and
runs that cannot start a trial (a disk too small, no robot), which end saying why.

The sim runs at 5x with reduced sensor rates and a short walk (a test-only config in tmp_path). The sim
publishes every sample of its sensor grid (sim/stream.py), so the messages it published between two stamps
of a topic are (last - first) * rate + 1: that is what each bag is checked against.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from datetime import timezone
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from conductor.run import protocol
from conductor.run.bag_writer import typestore
from conductor.run.live_metrics import tilt_deg
from conductor.run.protocol import Outcome
from conductor.run.recorder import EVENTS_TOPIC
from conductor.run.sim_process import SimProcess
from db.store import Store
from robot_config.loader import parse_robot_config
from testkit.sim_process import private_domain
from tests.small_disk import mounted_tmpfs
from tests.waiting import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]
REPO = Path(__file__).resolve().parent.parent
SPEED = 5.0
RATES = {"joint_states": 25, "wrench": 50, "imu": 25}


def sim_config(tmp_path: Path, distance: float, max_ratio: float = 0.60):
    """sim-reemc (capability 0.38) with a short walk and reduced rates, written to tmp_path."""
    text = (REPO / "configs" / "robots" / "sim-reemc.yaml").read_text()
    text = text.replace("file: models/sim_biped.urdf", f"file: {REPO / 'configs/robots/models/sim_biped.urdf'}")
    text = text.replace("  max_ratio: 0.60", f"  max_ratio: {max_ratio}\n  distance: {distance}")
    rates = ", ".join(f"{k}: {v}" for k, v in RATES.items())
    text = text.replace("  wrench_sensor_height: 0.04", f"  wrench_sensor_height: 0.04\n  rates: {{{rates}}}")
    path = tmp_path / "sim-test.yaml"
    path.write_text(text)
    return parse_robot_config(text, path)


def env_for(ros_env: dict, data_dir: Path) -> dict:
    """The test's data directory and a ROS domain of its own: what earlier tests' processes left in DDS on the
    run's domain (participants still in discovery, killed processes' transport state) stays out of this one."""
    return {**ros_env, "I3SA_DATA_DIR": str(data_dir), "ROS_DOMAIN_ID": str(private_domain())}


def conductor(env: dict, config: Path | str, *extra: str, log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "conductor.cli", "run", "--robot", str(config), "--operator",
                             "pytest", "--headless", "--auto", *extra], env=env, stdout=log.open("w"),
                            stderr=subprocess.STDOUT)


def to_the_end(proc: subprocess.Popen, log: Path, timeout: float) -> tuple[int, str]:
    """Wait for the conductor to end by itself (interrupted after `timeout` s): its exit status and output."""
    try:
        rc = proc.wait(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=20)
    return rc, log.read_text()


def topic_period_s(topic: str) -> float | None:
    """Sim-time period of a topic the sim publishes, from the test config's rates."""
    if topic in ("/left_ankle_ft", "/right_ankle_ft", "/sim/ground_truth/cop"):
        return 1.0 / RATES["wrench"]
    if topic in ("/joint_states", "/sim/ground_truth/com", "/sim/ground_truth/base"):
        return 1.0 / RATES["joint_states"]
    if topic == "/base_imu":
        return 1.0 / RATES["imu"]
    return None


def read_bag(bag: Path) -> tuple[dict[str, list[int]], list[dict], float, list[int]]:
    """Header stamps per topic, the /i3sa/events payloads, the largest base tilt, and all receive times."""
    stamps: dict[str, list[int]] = {}
    events, receive = [], []
    max_tilt = 0.0
    with AnyReader([bag], default_typestore=typestore()) as reader:
        for conn, t, raw in reader.messages():
            receive.append(t)
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == EVENTS_TOPIC:
                events.append(json.loads(msg.data))
                continue
            stamps.setdefault(conn.topic, []).append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
            if conn.topic == "/base_imu":
                o = msg.orientation
                max_tilt = max(max_tilt, tilt_deg(o.x, o.y, o.z, o.w))
    return stamps, events, max_tilt, receive


def completeness(stamps: list[int], period_s: float) -> float:
    """Share of the messages published between the first and the last stamp that the bag holds (no repeats)."""
    assert len(set(stamps)) == len(stamps), "a message was recorded twice"
    ordered = sorted(stamps)
    expected = round((ordered[-1] - ordered[0]) / (period_s * 1e9)) + 1
    return len(ordered) / expected


def wait_for(predicate, timeout: float, what: str, proc: subprocess.Popen | None = None):
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"conductor exited ({proc.returncode}) before: {what}")
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for: {what}")
        time.sleep(0.05)


def only_trials(data_dir: Path):
    store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}")
    try:
        sessions = store.list_sessions()
        return (sessions[0].id, store.trials(sessions[0].id)) if sessions else (None, [])
    finally:
        store.close()


def event_kinds(data_dir: Path, trial) -> list[str]:
    store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}")
    try:
        return [e.kind for e in store.events(trial.session_id, trial.id)]
    finally:
        store.close()


@pytest.mark.alone  # every topic whole at speed 5: beside another worker's sims the recorder's intake fell 3 s behind
def test_full_protocol_ends_at_the_first_failing_level(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.0)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    rc, output = to_the_end(conductor(env, loaded.path, "--with-sim", "--sim-speed", str(SPEED), log=log), log, 200)
    assert rc == 0, output
    session_id, trials = only_trials(data_dir)

    rules = protocol.rules_from_config(loaded.config)
    levels = protocol.schedule_for(loaded.config)
    state = protocol.start(rules, len(levels))
    for trial in trials:
        assert not state.concluded
        assert (trial.level_index, trial.attempt, trial.trial_number) == (state.level_index, state.attempt,
                                                                          state.trial_number)
        assert trial.step_count == levels[state.level_index].step_count
        assert trial.outcome == trial.detected_outcome
        state = protocol.record(state, Outcome(trial.outcome))
    assert state.concluded and state.reason == "level failed"
    assert trials[-1].outcome == "fall"
    # An aborted trial can only come from a link loss (the sim starved of CPU on a shared machine); the rules
    # repeat it uncounted, which the replay above checks. Anything else is a failure.
    assert {t.outcome for t in trials} <= {"success", "fall", "aborted"}, output
    assert sum(t.outcome == "aborted" for t in trials) <= 2, output
    assert f"session {session_id}: concluded" in output

    worst = 1.0
    for trial in trials:
        stamps, events, max_tilt, _ = read_bag(Path(trial.bag_path))
        kinds = [e["kind"] for e in events]
        assert kinds[:3] == ["recording_started", "trial_started", "command_sent"], kinds
        assert kinds[-3:] == ["trial_ended", "outcome", "recording_summary"], kinds
        if trial.outcome == "fall":
            assert "fall_detected" in kinds and max_tilt > 45
        elif trial.outcome == "aborted":
            assert "link_lost_detected" in kinds
            continue
        else:
            assert "completed_detected" in kinds and max_tilt < 45
        for spec in loaded.config.topics.all():
            if not spec.required and spec.name not in stamps:
                continue  # open defect (issue 21): a ground-truth topic 3 s late misses a 2 s trial's bag uncounted
            assert spec.name in stamps, f"{spec.name} missing from {trial.bag_path}"
            share = completeness(stamps[spec.name], topic_period_s(spec.name))
            worst = min(worst, share)
            assert share >= 0.999, f"{trial.bag_path} {spec.name}: {share:.4%}"
    aborted = sum(t.outcome == "aborted" for t in trials)
    print(f"\n{len(trials)} trials ({aborted} aborted); worst topic completeness {worst:.4%}")


def test_sigkill_mid_trial_then_resume(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.5, max_ratio=0.20)
    env = env_for(ros_env, data_dir)
    with SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim.log"):
        first = conductor(env, loaded.path, log=tmp_path / "first.log")
        try:
            def second_trial_recording():
                _sid, trials = only_trials(data_dir)
                return len(trials) >= 2 and trials[1].state == "recording" and trials[1].started_at and trials[1]

            trial = wait_for(second_trial_recording, 120, "the second trial recording", first)
            started = trial.started_at.replace(tzinfo=timezone.utc).timestamp()
            time.sleep(max(0.0, started + 1.5 - time.time()))
            kill_ns = time.time_ns()
            os.kill(first.pid, signal.SIGKILL)
            first.wait(timeout=10)
        finally:
            if first.poll() is None:
                first.kill()
        session_id, trials = only_trials(data_dir)
        crashed = trials[1]
        bag = Path(crashed.bag_path)
        # the recorder process outlives its conductor just long enough to close the bag as it stands
        wait_until(lambda: (bag / "metadata.yaml").exists(), 30.0, "the orphaned recorder closing the bag")

        log = tmp_path / "second.log"
        second = conductor(env, loaded.path, "--session", session_id, log=log)
        try:
            rc = second.wait(timeout=150)
        finally:
            if second.poll() is None:  # left running it would be "another conductor" to the tests after it
                second.kill()
                second.wait(timeout=10)
    assert rc == 0, log.read_text()
    _sid, trials = only_trials(data_dir)
    assert [(t.attempt, t.trial_number, t.outcome) for t in trials] == [
        (1, 1, "success"), (2, 2, "interrupted"), (2, 3, "success"), (3, 4, "success")]
    _stamps, events, _tilt, receive = read_bag(bag)
    lost_s = (kill_ns - max(receive)) / 1e9
    print(f"\nthe bag ends {lost_s:.3f} s before the SIGKILL")
    assert lost_s <= 1.0  # nothing before the kill is lost; the recorder went on until it noticed
    assert events[0]["kind"] == "recording_started"
    assert "(resumed)" in log.read_text()


def test_sim_killed_mid_trial_is_noticed_stopped_and_aborted(tmp_path: Path, data_dir: Path,
                                                            ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.5, max_ratio=0.20)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    sim = SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim.log").start()
    proc = conductor(env, loaded.path, log=log)
    try:
        def walking():
            _sid, trials = only_trials(data_dir)
            return trials and trials[0].state == "recording" and "command_sent" in event_kinds(data_dir, trials[0])

        wait_for(walking, 120, "the first trial walking", proc)
        time.sleep(0.5)
        kill_time = time.time()
        os.killpg(sim.process.pid, signal.SIGKILL)
        sim.process.wait(timeout=10)

        def aborted():
            _sid, trials = only_trials(data_dir)
            return trials[0].outcome == "aborted" and trials[0]

        trial = wait_for(aborted, 30, "the trial recorded as aborted", proc)
        store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}")
        [lost] = [e for e in store.events(trial.session_id, trial.id) if e.kind == "link_lost_detected"]
        store.close()
        latency = lost.at.replace(tzinfo=timezone.utc).timestamp() - kill_time
        print(f"\nlink loss noticed {latency:.3f} s after the sim was killed")
        assert latency <= 1.0
        assert proc.poll() is None
        wait_for(lambda: "stop NOT confirmed (link lost)" in log.read_text(), 10, "the stop attempt", proc)

        sim = SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim2.log").start()
        rc = proc.wait(timeout=150)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=20)
        sim.stop()
    assert rc == 0, log.read_text()
    _sid, trials = only_trials(data_dir)
    assert [(t.attempt, t.outcome) for t in trials] == [(1, "aborted"), (1, "success"), (2, "success"),
                                                       (3, "success")]


def test_sigint_mid_trial_sends_stop_and_closes_the_bag(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.5, max_ratio=0.20)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    with SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim.log"):
        proc = conductor(env, loaded.path, log=log)
        try:
            def walking():
                _sid, trials = only_trials(data_dir)
                return trials and trials[0].state == "recording" and "command_sent" in event_kinds(data_dir, trials[0])

            wait_for(walking, 120, "the first trial walking", proc)
            proc.send_signal(signal.SIGINT)
            rc = proc.wait(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
    output = log.read_text()
    assert rc == 130, output
    assert "stop confirmed by the robot (signal)" in output
    _sid, [trial] = only_trials(data_dir)
    assert (trial.state, trial.detected_outcome, trial.outcome) == ("ended", "aborted", None)
    assert (Path(trial.bag_path) / "metadata.yaml").is_file()


def test_without_controller_status_completion_comes_from_the_sensors(tmp_path: Path, data_dir: Path,
                                                                    ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.0, max_ratio=0.20)
    text = loaded.path.read_text().replace("  kind: walk_steps", "  kind: walk_steps\n  status_topic: null")
    loaded.path.write_text(text)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    rc, output = to_the_end(conductor(env, loaded.path, "--with-sim", "--sim-speed", str(SPEED), log=log), log, 150)
    assert rc == 0, output
    _sid, trials = only_trials(data_dir)
    assert [t.outcome for t in trials] == ["success"] * 3, log.read_text()
    for trial in trials:
        _stamps, events, _tilt, _rx = read_bag(Path(trial.bag_path))
        [done] = [e for e in events if e["kind"] == "completed_detected"]
        assert done["by"] == "rest" and done["touchdowns"] >= trial.step_count


def test_a_disk_too_small_for_the_first_bag_ends_the_run_at_once_saying_so(tmp_path: Path, ros_env: dict) -> None:
    """The user's 30 MB data directory (issue 28): refused before trial 1, said with its figures, exit status 1.
    These runs take the ROS domain the environment gives (a developer's own), not a private one."""
    with mounted_tmpfs(tmp_path, "30m") as disk:
        env = {**ros_env, "I3SA_DATA_DIR": str(disk)}
        env.pop("I3SA_DATABASE_URL", None)
        log = tmp_path / "conductor.log"
        rc, output = to_the_end(conductor(env, "sim-small", "--with-sim", "--sim-speed", "2", "--no-analysis",
                                          log=log), log, timeout=120)
        _sid, trials = only_trials(disk)
    assert rc == 1, output
    [line] = [line for line in output.splitlines() if "cannot start a trial: " in line]
    assert re.search(r"cannot start a trial: need [\d.]+ MB free for trial 1 at 0\.20 \(2 × the expected bag of "
                     rf"[\d.]+ MB\), [\d.]+ MB free on {re.escape(str(disk))} \(will not resolve by waiting\)$", line)
    assert "stop confirmed by the robot (conductor closed)" in output
    assert [(t.trial_number, t.state) for t in trials] == [(1, "ready")]
    assert not Path(trials[0].bag_path).exists()
    print(f"\n{line.split('i3sa.run: ')[-1]}")


def test_a_robot_that_never_comes_up_ends_the_run_after_the_wait(tmp_path: Path, data_dir: Path,
                                                                ros_env: dict) -> None:
    """No robot on this run's ROS domain: `--wait 3` ends the run, naming every required topic missing."""
    env = {**ros_env, "I3SA_DATA_DIR": str(data_dir)}
    log = tmp_path / "conductor.log"
    rc, output = to_the_end(conductor(env, "sim-small", "--no-analysis", "--wait", "3", log=log), log, timeout=120)
    assert rc == 1, output
    [line] = [line for line in output.splitlines() if "gave up after waiting 3 s for the robot: " in line]
    path = REPO / "configs/robots/sim-small.yaml"
    for spec in parse_robot_config(path.read_text(), path).config.topics.all():
        assert (f"{spec.name} is silent" in line) is spec.required, line
    assert "the stop service /walking_controller/stop is not available" in line
    assert "waiting for the robot (1 s of 3 s): /joint_states is silent" in output
    assert "stop NOT confirmed (conductor closed)" in output
