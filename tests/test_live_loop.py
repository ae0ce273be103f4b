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

from conductor.run.sim_process import SimProcess
from cpu_hogs import cpu_hogs
from db.store import Store
from test_run_headless import SPEED, conductor, env_for, event_kinds, only_trials, sim_config, wait_for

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


def test_sim_small_protocol_beside_two_cpu_hogs_has_no_false_faults(tmp_path: Path, data_dir: Path,
                                                                   ros_env: dict) -> None:
    with cpu_hogs(2):
        rc, output = headless_with_sim(tmp_path, data_dir, ros_env, "sim-small", 2.0, timeout=1200)
    _sid, trials = only_trials(data_dir)
    print(f"\n{len(trials)} trials: {[t.outcome for t in trials]}")
    assert rc == 0, output
    assert "link_lost" not in output and "NOT confirmed" not in output, output
    assert not [t for t in trials if t.outcome == "aborted"], output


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
