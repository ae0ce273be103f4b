"""Simulated robot: CPU use, achieved real-time factor and command latency of `python -m sim` at default rates.

Measured on a private ROS domain while the sim walks sim-reemc (joint states 500 Hz, wrenches 2 x 1 kHz,
IMU 500 Hz, ground truth on: about 5,000 messages per sim second). CPU from /proc/<pid>/stat (utime +
stime) over WINDOW wall seconds; the achieved real-time factor from the sim's own reports on
/walking_controller/real_time_factor; the listener is recorder-like (raw subscriptions to every topic, in
this process); the speed-4 run is repeated with every sim thread pinned to one CPU. Command latency:
start / stop / reset from an independent client process (benchmarks/sim_client.py) while the sim streams at
speed 8 to the listener and is behind: the round trip, and the answer time (request sent -> the sim writing
its reply, by the reply's DDS source timestamp), which leaves out the reply's way back to a busy client.
Targets: speed 4 with the listener holds >= 3.5x real time; commands answered within 50 ms (p99).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
WINDOW = 8.0
SPEEDS = (1.0, 2.0, 4.0, 8.0)
LATENCY_SPEED = 8.0
ROUNDS = 150  # calls per command: a p99 needs well over 100 (of 40 it is all but the largest one)
STEP_LENGTH = 0.172


@dataclass(frozen=True)
class Streaming:
    """One measurement: speed, listener or not, CPU share of one core, achieved RTF, messages heard per s."""

    speed: float
    listener: bool
    cpu: float
    achieved: float
    heard: float


def _env() -> dict[str, str]:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_STATIC_PEERS="127.0.0.1",
               PYTHONUNBUFFERED="1")
    env.pop("ROS_LOCALHOST_ONLY", None)
    return env


def generation_time() -> float:
    """CPU seconds to precompute a 24-step trial (the paper's 20 % level) of sim-reemc at default rates."""
    from sim.footsteps import plan_walk_steps, standing_stance
    from sim.main import load
    from sim.trajectory import generate_walk

    sm, params = load("sim-reemc")
    stance = standing_stance(0.0, params.step_width)
    steps = plan_walk_steps(stance, 24, 0.2 * params.leg_length)
    t0, c0 = time.perf_counter(), time.process_time()
    trial = generate_walk(sm, params, stance, steps, 1.0)
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"trial generation: {cpu:.2f} s CPU ({elapsed:.2f} s wall) for a {trial.duration:.1f} s trial"
          f" ({len(trial)} samples at {params.base_rate:g} Hz)")
    return cpu


def pin(pid: int, cpu: int) -> None:
    """Pin every thread of process `pid` (and so what they start later) to one CPU."""
    for task in Path(f"/proc/{pid}/task").iterdir():
        os.sched_setaffinity(int(task.name), {cpu})


def _walking_sim(speed: float, sensors: bool, nsteps: int | None = None, pinned: bool = False):
    """A started sim walking at `speed` and a listener on its domain (caller closes both)."""
    sys.path.insert(0, str(ROOT))
    from benchmarks.sim_client import RawListener
    from testkit.sim_process import ready, start_sim

    proc = start_sim(ROOT / "configs" / "robots" / "sim-reemc.yaml", _env(), speed=speed)
    listener = None
    try:
        ready(proc)
        if pinned:
            pin(proc.pid, max(os.sched_getaffinity(0)))
        listener = RawListener(proc.domain, sensors=sensors)
        listener.wait_for(lambda: listener.status == "idle", 30.0, "idle")
        listener.set_walk(nsteps or min(80, math.ceil(speed * (WINDOW + 4))), STEP_LENGTH)
        ok, message, _ = listener.trigger("/walking_controller/start")
        assert ok, message
        listener.wait_for(lambda: listener.status == "walking", 60.0, "walking")
    except BaseException:
        if listener is not None:
            listener.close()
        proc.stop()
        raise
    return proc, listener


def streaming(speed: float, sensors: bool, pinned: bool = False) -> Streaming:
    """CPU share, achieved RTF and messages heard per second while the sim walks at `speed` (on one CPU)."""
    from testkit.sim_process import cpu_seconds

    proc, listener = _walking_sim(speed, sensors, pinned=pinned)
    try:
        time.sleep(1.0)
        c0, t0, n0 = cpu_seconds(proc.pid), time.monotonic(), listener.count
        time.sleep(WINDOW)
        c1, t1, n1 = cpu_seconds(proc.pid), time.monotonic(), listener.count
        walking = listener.status == "walking"
        reports = [a for t, a, _ in listener.rtf if t0 + 1.0 <= t <= t1 + 0.5]
    finally:
        listener.close()
        proc.stop()
    result = Streaming(speed, sensors, (c1 - c0) / (t1 - t0), float(np.mean(reports)) if reports else float("nan"),
                       (n1 - n0) / (t1 - t0))
    who = ("recorder-like listener" if sensors else "no subscriber") + (", sim pinned to one CPU" if pinned else "")
    note = "" if walking else " (walk ended inside the window)"
    print(f"speed {speed:g}, {who}: {100 * result.cpu:5.1f} % of one core, achieved {result.achieved:.2f}x real"
          f" time, {result.heard:,.0f} msgs/s heard{note}", flush=True)
    return result


def latencies() -> dict[str, dict[str, np.ndarray]]:
    """Per command, round trips and the sim's answer times (ms) from a separate client process while the sim
    streams at LATENCY_SPEED."""
    proc, listener = _walking_sim(LATENCY_SPEED, True, nsteps=10)
    try:
        ok, message, _ = listener.trigger("/walking_controller/stop")
        assert ok, message
        listener.wait_for(lambda: listener.status == "done", 60.0, "done")
        ok, message, _ = listener.trigger("/walking_controller/reset")
        assert ok, message
        env = dict(_env(), ROS_DOMAIN_ID=str(proc.domain))
        out = subprocess.run([sys.executable, "-m", "benchmarks.sim_client", str(ROUNDS)], cwd=ROOT, env=env,
                             capture_output=True, text=True, timeout=300, check=True)
        behind = [a for _, a, _ in listener.rtf[-5:]]
    finally:
        listener.close()
        proc.stop()
    print(f"while measuring latency the sim achieved {np.mean(behind):.2f}x of the requested {LATENCY_SPEED:g}x")
    rows = json.loads(out.stdout.strip().splitlines()[-1])
    return {name: {k: np.asarray(v) for k, v in kinds.items()} for name, kinds in rows.items()}


def main() -> int:
    """Print the measurements; fail when a target is missed."""
    generation_time()
    streaming(1.0, False)
    runs = [streaming(s, True) for s in SPEEDS]
    one_core = streaming(4.0, True, pinned=True)
    lat = latencies()
    for name, kinds in lat.items():
        for kind, ms in kinds.items():
            p50, p99 = np.percentile(ms, 50), np.percentile(ms, 99)
            print(f"{name:5s} {kind.replace('_', ' '):10s} at speed {LATENCY_SPEED:g}: p50 {p50:.1f} ms, p99"
                  f" {p99:.1f} ms, max {ms.max():.1f} ms ({len(ms)} calls)")
    worst = max(float(np.percentile(kinds["answer"], 99)) for kinds in lat.values())
    at4 = min(one_core.achieved, next(r.achieved for r in runs if r.speed == 4.0))
    print(f"targets: speed 4 holds {at4:.2f}x, pinned or not (>= 3.5x: {'met' if at4 >= 3.5 else 'MISSED'}),"
          f" worst command answered in p99 {worst:.1f} ms (< 50 ms: {'met' if worst < 50 else 'MISSED'})")
    return 0 if at4 >= 3.5 and worst < 50 else 1


if __name__ == "__main__":
    sys.exit(main())
