"""No orphan robot: `kill -9` of `i3sa run --with-sim` mid-trial, and the simulator it started ends with it
and leaves the ROS graph (issue 15 item 2)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from db.store import Store
from testkit.sim_sessions import REPO, small_sim_config
from tests.waiting import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.slow]

ALONE = """
import rclpy
from rclpy.context import Context
from sim.probe import find_other
context = Context()
rclpy.init(context=context)
other = find_other(context, timeout=3.0)
print("alone" if other is None else f"other: {other.describe()}", flush=True)
context.try_shutdown()
"""


def children(pid: int) -> list[int]:
    """The pids whose parent is `pid` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] if Path(f"/proc/{pid}").exists() \
        else "X"
    return state not in ("Z", "X")


def recording(data_dir: Path) -> bool:
    if not (data_dir / "i3sa.db").exists():
        return False
    store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}", readonly=True)
    try:
        return any(t.state == "recording" for s in store.list_sessions() for t in store.trials(s.id))
    finally:
        store.close()


def test_kill_9_of_the_conductor_takes_its_simulator_with_it(tmp_path: Path, data_dir: Path, ros_env: dict) -> None:
    config = small_sim_config(tmp_path, seed=5)
    env = {**ros_env, "I3SA_DATA_DIR": str(data_dir)}
    log = tmp_path / "run.log"
    with log.open("w") as out:
        conductor = subprocess.Popen([sys.executable, "-m", "conductor.cli", "run", "--robot", str(config),
                                      "--operator", "pytest", "--headless", "--auto", "--with-sim", "--no-analysis"],
                                     env=env, stdout=out, stderr=subprocess.STDOUT, cwd=REPO)
    sims: list[int] = []
    try:
        wait_until(lambda: recording(data_dir), 120, "the first trial recording")
        sims[:] = wait_until(lambda: children(conductor.pid), 10, "the simulator child")
        conductor.send_signal(signal.SIGKILL)
        conductor.wait(timeout=10)
        wait_until(lambda: not any(alive(pid) for pid in sims), 15, f"the simulator {sims} to end with its parent")
    finally:
        if conductor.poll() is None:
            conductor.kill()
        for pid in sims:
            if alive(pid):
                os.killpg(pid, signal.SIGKILL)  # the test failed: leave no simulator behind
    probe = subprocess.run([sys.executable, "-c", ALONE], env=env, capture_output=True, text=True, timeout=60,
                           cwd=REPO)
    assert probe.stdout.strip() == "alone", probe.stdout + probe.stderr
