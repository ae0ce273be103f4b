"""The live loop on a busy machine: the conductor's own lag is a warning, a robot's real outage is a fault.

Real processes over DDS: `i3sa sim` and `i3sa run --headless --auto`. The conductor itself is frozen
(SIGSTOP) to stand in for a starved process; the simulator is frozen to stand in for a robot that stops
answering; whole protocols run beside CPU hogs at the same priority.
"""

from __future__ import annotations

import json
import os
import signal
import time
from datetime import timezone
from pathlib import Path

import pytest
from cpu_hogs import cpu_hogs
from test_run_headless import SPEED, conductor, env_for, event_kinds, only_trials, sim_config, wait_for

from analysis.events import detect_contacts
from analysis.indicators import IndicatorConfig, compute_indicators
from analysis.pipeline import load_model, wrench_convention
from analysis.preprocess import preprocess
from analysis.sources.bag import BagTopics, read_bag
from conductor.run.sim_process import SimProcess
from db.store import Store
from robot_config import load_robot_config
from testkit.ground_truth import COM_TOPIC, COP_TOPIC, horizontal_error, truth_on
from tests.cli_run import i3sa

pytestmark = [pytest.mark.ros, pytest.mark.slow]
REPO = Path(__file__).resolve().parent.parent


def events_of(data_dir: Path, kind: str) -> list:
    store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}")
    try:
        sessions = store.list_sessions()
        return [e for e in store.events(sessions[0].id) if e.kind == kind] if sessions else []
    finally:
        store.close()


def first_trial_walking(data_dir: Path):
    _sid, trials = only_trials(data_dir)
    return trials and trials[0].state == "recording" and "command_sent" in event_kinds(data_dir, trials[0])


def test_a_frozen_conductor_is_lag_not_link_loss(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.5, max_ratio=0.20)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    with SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim.log"):
        proc = conductor(env, loaded.path, "--no-analysis", log=log)
        try:
            wait_for(lambda: first_trial_walking(data_dir), 120, "the first trial walking", proc)
            os.kill(proc.pid, signal.SIGSTOP)  # the conductor gets no CPU at all for 1.5 s
            deadline = time.monotonic() + 1.5
            while time.monotonic() < deadline:
                time.sleep(0.05)
            os.kill(proc.pid, signal.SIGCONT)
            rc = proc.wait(timeout=200)
        finally:
            os.kill(proc.pid, signal.SIGCONT) if proc.poll() is None else None
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=20)
    output = log.read_text()
    assert rc == 0, output
    _sid, trials = only_trials(data_dir)
    assert [t.outcome for t in trials] == ["success"] * 3, output
    assert "link_lost" not in output and "NOT confirmed" not in output
    assert "warning conductor_lag" in output, output
    assert events_of(data_dir, "conductor_lag"), "the lag is on the record"
    for bag, topics in bag_losses(trials).items():  # the recorder runs on while the conductor is frozen
        assert all(t.get("missing", 0) == 0 for t in topics.values()), (bag, topics)


@pytest.mark.alone  # a frozen conductor beside another test's sims: once in five runs it never heard the sim again
def test_a_conductor_frozen_across_the_end_of_a_walk_ends_it_as_the_success_it_was(tmp_path: Path, data_dir: Path,
                                                                                  ros_env: dict) -> None:
    from testkit.sim_process import SimListener

    loaded = sim_config(tmp_path, distance=1.5, max_ratio=0.20)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    with SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim.log") as sim:
        listener = SimListener(int(env["ROS_DOMAIN_ID"]), sensors=False)
        proc = conductor(env, loaded.path, "--no-analysis", log=log)
        frozen = False
        try:
            wait_for(lambda: first_trial_walking(data_dir), 120, "the first trial walking", proc)
            os.kill(proc.pid, signal.SIGSTOP)  # the conductor sees nothing of the walk's end (walking -> done)
            frozen = True
            listener.wait_status("done", 120.0)
            os.kill(proc.pid, signal.SIGCONT)
            frozen = False
            rc = proc.wait(timeout=300)
        finally:
            if frozen:
                os.kill(proc.pid, signal.SIGCONT)
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=20)
            listener.close()
        assert sim.running
    output = log.read_text()
    assert rc == 0, output
    _sid, trials = only_trials(data_dir)
    assert [(t.outcome, t.detected_outcome) for t in trials] == [("success", "success")] * 3, output


def test_a_frozen_robot_is_caught_and_the_stop_retried_until_it_answers(tmp_path: Path, data_dir: Path,
                                                                        ros_env: dict) -> None:
    loaded = sim_config(tmp_path, distance=1.5, max_ratio=0.20)
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    sim = SimProcess(loaded.path, SPEED, env=env, log_path=tmp_path / "sim.log").start()
    proc = conductor(env, loaded.path, "--no-analysis", log=log)
    frozen = False
    try:
        wait_for(lambda: first_trial_walking(data_dir), 120, "the first trial walking", proc)
        os.killpg(sim.process.pid, signal.SIGSTOP)
        frozen, freeze_time = True, time.time()
        wait_for(lambda: events_of(data_dir, "link_lost_detected"), 10, "the link loss", proc)
        wait_for(lambda: "stop NOT confirmed (link lost)" in log.read_text(), 10, "the unconfirmed stop", proc)
        deadline = freeze_time + 2.0
        while time.time() < deadline:
            time.sleep(0.05)
        os.killpg(sim.process.pid, signal.SIGCONT)
        frozen = False
        wait_for(lambda: "stop confirmed by the robot (link lost, attempt" in log.read_text(), 20,
                 "the stop confirmed on a retry", proc)
        rc = proc.wait(timeout=200)
    finally:
        if frozen:
            os.killpg(sim.process.pid, signal.SIGCONT)
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=20)
        sim.stop()
    output = log.read_text()
    assert rc == 0, output
    [lost] = events_of(data_dir, "link_lost_detected")
    latency = lost.at.replace(tzinfo=timezone.utc).timestamp() - freeze_time
    print(f"\nlink loss noticed {latency:.3f} s after the sim was frozen")
    assert latency <= 1.0
    _sid, trials = only_trials(data_dir)
    assert [(t.attempt, t.outcome) for t in trials] == [(1, "aborted"), (1, "success"), (2, "success"),
                                                       (3, "success")]
    [cause] = events_of(data_dir, "link_loss_cause")
    assert json.loads(cause.payload)["cause"] == "robot_gap" and cause.trial_id == trials[0].id, cause.payload
    assert "warning link_loss_cause: the link came back: the robot paused sending" in output, output


def headless_with_sim(tmp_path: Path, data_dir: Path, ros_env: dict, robot: str, speed: float,
                      timeout: float) -> tuple[int, str]:
    env = env_for(ros_env, data_dir)
    log = tmp_path / "conductor.log"
    proc = conductor(env, REPO / "configs" / "robots" / f"{robot}.yaml", "--with-sim", "--sim-speed", str(speed),
                     "--no-analysis", log=log)
    try:
        rc = proc.wait(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=30)
    return rc, log.read_text()


def bag_losses(trials) -> dict[str, dict]:
    """Per trial bag, its stated account (`message_loss` in its custom data): {topic: {recorded, expected, ...}}."""
    import yaml

    from analysis.message_loss import LossReport

    out = {}
    for trial in trials:
        meta = yaml.safe_load((Path(trial.bag_path) / "metadata.yaml").read_text())
        custom = meta["rosbag2_bagfile_information"]["custom_data"]
        out[trial.bag_path] = LossReport.from_json(custom["message_loss"]).topics
    return out


@pytest.mark.alone  # two hogs on a two-core machine: another test beside them would be a third and a fourth
def test_sim_small_protocol_beside_two_cpu_hogs_records_every_message_and_analyses(tmp_path: Path, data_dir: Path,
                                                                                  ros_env: dict) -> None:
    with cpu_hogs(2):  # at speed 1: the robot's own rates (about 5,000 messages a second), as a lab records them
        rc, output = headless_with_sim(tmp_path, data_dir, ros_env, "sim-small", 1.0, timeout=1800)
    sid, trials = only_trials(data_dir)
    print(f"\n{len(trials)} trials: {[t.outcome for t in trials]}")
    assert rc == 0, output
    assert "link_lost" not in output and "NOT confirmed" not in output, output
    assert not [t for t in trials if t.outcome == "aborted"], output
    for bag, topics in bag_losses(trials).items():
        for topic, account in topics.items():
            if "expected" in account:
                assert account["recorded"] >= 0.999 * account["expected"], (bag, topic, account)
    env = env_for(ros_env, data_dir)
    with cpu_hogs(2):
        analysed = i3sa("analyze", "--session", sid, env=env)
        report = i3sa("report", sid, "--out", str(tmp_path / "report"), env=env)
        export = i3sa("export", sid, "--out", str(tmp_path / "export"), env=env)
    for done in (analysed, report, export):
        assert done.returncode == 0, done.args + [done.stdout, done.stderr]
    assert (tmp_path / "report" / "table2.csv").is_file() and (tmp_path / "export" / "index.yaml").is_file()
    loaded = load_robot_config("sim-small")
    model = load_model(loaded)
    topics = BagTopics.from_config(loaded.config)
    for trial in [t for t in trials if t.outcome == "success"][:2]:
        data = read_bag(Path(trial.bag_path), topics, model.joint_names, rate=200.0)
        ev = detect_contacts(data.t, data.left.force[:, 2], data.right.force[:, 2])
        full = preprocess(model, data, ev.left, ev.right, torques=False)
        cfg = IndicatorConfig(leg_length=loaded.config.leg_length, norm_mass=loaded.config.mass,
                              wrench=wrench_convention(loaded, model, csv=False))
        ind = compute_indicators(model, full, ev.left, ev.right, cfg)
        cop = horizontal_error(ind.cop, truth_on(data, COP_TOPIC, data.t), ev.left | ev.right)
        com = horizontal_error(ind.com, truth_on(data, COM_TOPIC, data.t))
        assert cop < 0.005 and com < 0.005, f"{trial.bag_path}: CoP {cop * 1e3:.2f} mm, CoM {com * 1e3:.2f} mm"


@pytest.mark.alone  # the sim and the conductor want a core each: what it measures is that, not a neighbour's load
def test_sim_reemc_at_speed_8_concludes_with_the_sim_slipping(tmp_path: Path, data_dir: Path,
                                                             ros_env: dict) -> None:
    rc, output = headless_with_sim(tmp_path, data_dir, ros_env, "sim-reemc", 8.0, timeout=1200)
    _sid, trials = only_trials(data_dir)
    assert rc == 0, output
    assert trials[-1].outcome in ("fall", "success"), output
    # The sim and the conductor want a core each here: a sim starved outright goes silent on every topic, and
    # the conductor may say so; what it must never do is blame the robot for one topic held back on the way.
    lost = [line for line in output.splitlines() if "fault link_lost" in line]
    assert all("every other required topic with it" in line for line in lost), output
    aborted = [t for t in trials if t.outcome == "aborted"]
    assert len(aborted) == len(lost), output
    assert "stop confirmed by the robot (conductor closed)" in output, output
