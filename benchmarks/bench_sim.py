"""Simulated robot: CPU use of `python -m sim` at speed 1 with the default rates, and trial generation time.

Target (issue 3): keeps real time on one core, i.e. well under 100 % of a core while streaming a walk
(joint states 500 Hz, wrenches 2 x 1 kHz, IMU 500 Hz, ground truth on). Measured from /proc/<pid>/stat
(utime + stime) over WINDOW seconds of walking, without and with a subscriber, on a private ROS domain.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WINDOW = 20.0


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


def streaming_cpu(subscribed: bool) -> float:
    """CPU fraction of one core used by the sim process while it streams a walk at speed 1."""
    sys.path.insert(0, str(ROOT))
    from tests.sim_process import SimListener, SimProcess

    config = ROOT / "configs" / "robots" / "sim-reemc.yaml"
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_STATIC_PEERS="127.0.0.1")
    env.pop("ROS_LOCALHOST_ONLY", None)
    proc = SimProcess(config, env, speed=1.0)
    listener = None
    try:
        proc.wait_ready()
        listener = SimListener(proc.domain, sensors=subscribed)
        listener.check_alone()
        listener.wait_status("idle", 30.0)
        listener.set_walk(24, 0.172, 1.0)
        reply = listener.trigger("/walking_controller/start")
        assert reply.success, reply.message
        time.sleep(1.5)
        c0, t0 = proc.cpu_seconds(), time.monotonic()
        time.sleep(WINDOW)
        c1, t1 = proc.cpu_seconds(), time.monotonic()
        assert listener.status == "walking", listener.status
    finally:
        if listener is not None:
            listener.close()
        proc.stop()
    share = (c1 - c0) / (t1 - t0)
    who = "every topic subscribed by a listener" if subscribed else "no subscriber"
    print(f"streaming at speed 1, default rates, {who}: {100 * share:.1f} % of one core over {t1 - t0:.1f} s")
    return share


def main() -> int:
    """Print both measurements; fail when the sim would not keep real time on one core."""
    generation_time()
    shares = [streaming_cpu(False), streaming_cpu(True)]
    return 0 if max(shares) < 0.9 else 1


if __name__ == "__main__":
    sys.exit(main())
