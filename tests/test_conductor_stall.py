"""A conductor held up itself is named as the conductor's, never as the robot's pause (issue 29 item 4).

Real processes over DDS: tests/fake_robot.py streams four topics at 500 Hz (its history keeps 1000 messages, 2 s);
a conductor process of its own (the real ROS link) is frozen with SIGSTOP for 5 s. Every receive gap it then notes
says how long the conductor itself was held up (its heartbeat), and none is the robot's. Whether the first message
after the stall is one the robot sent at once (a late burst: `conductor_lag`) or after a hole of what its history
no longer kept (`conductor_stall`, which `tests/test_liveness.py` pins down) depends on what the transport buffered.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from test_ros_link import FakeRobotProcess, load_config

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FROZEN_S = 5.0

CONDUCTOR = textwrap.dedent("""
    import json, sys, time
    from pathlib import Path
    from conductor.run.ros_link import RosLink
    from robot_config.loader import parse_robot_config
    path = Path(sys.argv[1])
    with RosLink(parse_robot_config(path.read_text(), path).config) as link:
        assert link.wait_for_publishers(30)
        while min(h.count for h in link.health() if h.required) < 500:
            time.sleep(0.05)
        print("streaming", flush=True)
        gaps, end = [], time.monotonic() + float(sys.argv[2])
        while time.monotonic() < end:
            gaps += link.take_gaps()
            time.sleep(0.05)
        gaps += link.take_gaps()
        print(json.dumps([[g.topic, g.kind, g.receive_gap_s, g.source_gap_s, g.held_up_s] for g in gaps]), flush=True)
""")


def test_a_frozen_conductor_names_its_own_stall_not_a_robot_pause(tmp_path: Path, ros_env: dict) -> None:
    load_config(tmp_path)
    robot = FakeRobotProcess(ros_env, tmp_path, "--rate", "500")
    conductor = subprocess.Popen([sys.executable, "-c", CONDUCTOR, str(tmp_path / "robot.yaml"), "20"], env=ros_env,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = conductor.stdout.readline()
        assert line.strip() == "streaming", conductor.stderr.read() if conductor.poll() is not None else line
        os.kill(conductor.pid, signal.SIGSTOP)
        deadline = time.monotonic() + FROZEN_S
        while time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(conductor.pid, signal.SIGCONT)
        out, err = conductor.communicate(timeout=60)
    finally:
        if conductor.poll() is None:
            os.kill(conductor.pid, signal.SIGCONT)
            conductor.kill()
        robot.kill()
    gaps = json.loads(out.strip().splitlines()[-1])
    assert gaps, err
    kinds = {kind for _topic, kind, *_ in gaps}
    assert kinds <= {"conductor_lag", "conductor_stall"}, gaps  # the robot never paused
    for _topic, _kind, receive, _source, held in gaps:
        assert held >= 0.8 * FROZEN_S and receive >= 0.8 * FROZEN_S, gaps  # the conductor's heartbeat saw it
