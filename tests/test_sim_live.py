"""The live loop of the simulated robot: a clock that slips instead of piling up, commands answered while
planning, one controller per domain, and a sim that dies with its parent. Real processes, real DDS."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from testkit.sim_process import (
    REPO,
    STOP_GRACE_S,
    SimListener,
    StampListener,
    private_domain,
    ready,
    sim_config,
    start_sim,
)
from tests.waiting import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RATES = {"joint_states": 50.0, "wrench": 100.0, "imu": 50.0}
# Heavy wrenches (2 x 1 kHz + the CoP) keep the sim from holding speed 50; the checked topics stay light.
HEAVY = {"joint_states": 100.0, "wrench": 1000.0, "imu": 100.0}
CHECKED = ("/joint_states", "/base_imu", "/sim/ground_truth/base")


def _gone(pid: int) -> bool:
    """Whether a process has exited (no such pid, or a zombie its new parent has not reaped yet)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state in ("Z", "X")


def test_clock_slips_with_continuous_stamps_and_reports_the_achieved_rate(tmp_path, ros_env):
    config = sim_config(tmp_path, rates=HEAVY, seed=2)
    proc = start_sim(config, ros_env, speed=50.0)
    listener = None
    try:
        ready(proc)
        listener = StampListener(proc.domain, CHECKED)
        wait_until(lambda: len(listener.rtf) >= 4, 60.0, "four real-time-factor reports")
        wait_until(lambda: all(len(s) > 200 for s in listener.stamps.values()), 60.0, "stamps on every topic")
        achieved, requested = listener.rtf[-1]
        assert requested == 50.0
        assert 0.0 < achieved < 0.9 * requested, listener.rtf
        period = int(1e9 / 100.0)
        for topic in CHECKED:
            stamps = np.asarray(listener.stamps[topic][5:])
            steps = np.diff(stamps)
            assert steps.min() > 0, f"{topic}: stamps not increasing"
            assert steps.max() <= 3 * period, f"{topic}: a gap of {steps.max() / 1e6:.1f} ms"
            assert np.all((stamps - stamps[0]) % period == 0), f"{topic}: stamps off the sensor grid"
        assert any("sim clock slipping" in line for line in proc.lines()), "\n".join(proc.lines())
    finally:
        if listener is not None:
            listener.close()
        assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


def test_stamps_never_run_ahead_of_the_wall_clock_at_speed_1(tmp_path, ros_env):
    proc = start_sim(sim_config(tmp_path, rates=RATES), ros_env, speed=1.0)
    listener = None
    try:
        ready(proc)
        listener = StampListener(proc.domain, ("/left_ankle_ft", "/joint_states"))
        wait_until(lambda: len(listener.rtf) >= 3, 60.0, "three real-time-factor reports")
        assert len(listener.stamps["/left_ankle_ft"]) > 100
        assert listener.lead_ns <= 0, f"a stamp {listener.lead_ns / 1e6:.3f} ms ahead of the wall clock"
        assert listener.rtf[-1][1] == 1.0
    finally:
        if listener is not None:
            listener.close()
        assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


def test_by_default_a_late_listener_does_not_slow_the_sim(tmp_path, ros_env):
    from std_msgs.msg import Float64

    from sim.intake import LAG_TOPIC

    proc = start_sim(sim_config(tmp_path, rates=RATES, seed=3), ros_env, speed=6.0)
    listener = None
    try:
        ready(proc)
        listener = StampListener(proc.domain, ("/joint_states",))
        lag = listener.node.create_publisher(Float64, LAG_TOPIC, 1)
        wait_until(lambda: listener.rtf and listener.rtf[-1][0] > 4.0, 60.0, "the sim at speed 6")
        reports = len(listener.rtf)

        def three_more_reports() -> bool:
            lag.publish(Float64(data=1.0))
            return len(listener.rtf) >= reports + 3
        wait_until(three_more_reports, 60.0, "three more real-time-factor reports")
        assert not any("a listener is" in line for line in proc.lines()), "\n".join(proc.lines())
    finally:
        if listener is not None:
            listener.close()
        assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


def test_with_pace_to_listener_a_late_listener_slows_the_sim_to_real_time_and_it_speeds_up_again(tmp_path, ros_env):
    from std_msgs.msg import Float64

    from sim.intake import LAG_TOPIC

    proc = start_sim(sim_config(tmp_path, rates=RATES, seed=3), ros_env, speed=6.0, args=("--pace-to-listener",))
    listener = None
    try:
        ready(proc)
        listener = StampListener(proc.domain, ("/joint_states",))
        lag = listener.node.create_publisher(Float64, LAG_TOPIC, 1)
        wait_until(lambda: listener.rtf and listener.rtf[-1][0] > 4.0, 60.0, "the sim at speed 6")

        def reports_after(lag_s: float, done) -> None:
            def check() -> bool:
                lag.publish(Float64(data=lag_s))
                return done(listener.rtf[-1][0])
            wait_until(check, 60.0, f"a real-time factor answering a listener {lag_s} s behind: {listener.rtf[-3:]}")

        reports_after(1.0, lambda achieved: achieved < 1.3)
        assert any("a listener is 1.00 s behind" in line for line in proc.lines()), "\n".join(proc.lines())
        assert min(a for a, _ in listener.rtf) > 0.8, f"slowed below real time: {listener.rtf}"
        reports_after(0.0, lambda achieved: achieved > 4.0)
    finally:
        if listener is not None:
            listener.close()
        assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    """One sim (reduced rates, speed 3) and a listener for the command tests."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = start_sim(sim_config(tmp_path_factory.mktemp("sim"), rates=RATES, seed=4), env, speed=3.0)
    ready(proc)
    listener = SimListener(proc.domain)
    listener.wait_status("idle", 30.0)
    yield proc, listener
    listener.close()
    assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


def test_start_answers_planning_then_walks(sim):
    proc, listener = sim
    listener.set_walk(4, 0.2, 0.8)
    before = len(listener.statuses)
    reply = listener.trigger("/walking_controller/start")
    assert reply.success and reply.message.startswith("planning 4 steps of 0.200 m"), reply.message
    listener.wait_status("done", 60.0)
    seen = [s for _, s in listener.statuses[before:]]
    assert seen == ["planning", "walking", "done"], seen
    assert listener.trigger("/walking_controller/reset").success
    listener.wait_status("idle", 10.0)


def test_stop_during_planning_cancels_the_plan(sim):
    proc, listener = sim
    listener.set_walk(40, 0.2, 1.0)
    before = len(listener.statuses)
    reply = listener.trigger("/walking_controller/start")
    assert reply.success, reply.message
    refused = listener.trigger("/walking_controller/reset")
    assert not refused.success and "planning" in refused.message
    stop = listener.trigger("/walking_controller/stop")
    assert stop.success and "cancelled" in stop.message, stop.message
    listener.wait_status("idle", 10.0)
    since = listener.latest_stamp("/joint_states")
    # A 40-step plan takes seconds of CPU; 8 sim seconds later a plan that was not cancelled would be walking.
    listener.wait_for(lambda: listener.latest_stamp("/joint_states") > since + int(8e9), 30.0, "8 s of sim time")
    seen = [s for _, s in listener.statuses[before:]]
    assert "walking" not in seen and seen[-1] == "idle", seen
    assert any("cancelled" in line for line in proc.lines())


def test_a_second_sim_on_the_domain_exits_3(sim, tmp_path):
    proc, _ = sim
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    second = start_sim(sim_config(tmp_path, rates=RATES), env, speed=1.0, domain=proc.domain)
    try:
        code = second.process.wait(timeout=60)
    except subprocess.TimeoutExpired:
        code = None
    finally:
        second.stop()
    assert code is not None, "the second sim kept running:\n" + "\n".join(second.lines() + ["--- first:"] + proc.lines())
    assert code == 3, "\n".join(second.lines())
    text = "\n".join(second.lines())
    assert f"another walking_controller is running on ROS_DOMAIN_ID={proc.domain}" in text
    assert f"pid {proc.pid}" in text and "ready" not in text


PARENT = """
import subprocess, sys, time
log = open(sys.argv[1], "w")
child = subprocess.Popen([sys.executable, "-m", "sim", "--robot", sys.argv[2], "--exit-with-parent"],
                         stdout=log, stderr=subprocess.STDOUT)
print(child.pid, flush=True)
while True:
    time.sleep(1)
"""


def test_the_sim_exits_when_its_parent_is_killed(tmp_path, ros_env):
    env = dict(ros_env, ROS_DOMAIN_ID=str(private_domain()))
    log = tmp_path / "sim.log"
    parent = subprocess.Popen([sys.executable, "-c", PARENT, str(log), str(sim_config(tmp_path, rates=RATES))],
                              cwd=REPO, env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert parent.stdout is not None
        pid = int(parent.stdout.readline())
        wait_until(lambda: "ready" in log.read_text(), 60.0, "the sim's ready line")
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        wait_until(lambda: _gone(pid), 10.0, "the sim to exit after its parent died")
        assert "parent process gone" in log.read_text()
    finally:
        if parent.poll() is None:
            parent.kill()
        if not _gone(pid):
            os.kill(pid, signal.SIGKILL)


@pytest.mark.parametrize("speed", ["nan", "inf", "0", "-1"])
def test_a_speed_that_is_not_a_positive_number_is_refused_before_the_sim_starts(speed):
    """`--speed nan` passed the old `<= 0` check and ended in a traceback from the sim clock."""
    done = subprocess.run([sys.executable, "-m", "sim", "--robot", "sim-small", "--speed", speed],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "--speed must be a positive number" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr
