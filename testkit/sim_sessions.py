"""Test and benchmark helper: a headless `i3sa run --with-sim` session of a small simulated robot, and its falls.

`small_sim_config` writes a variant of `sim-small` (short walk, reduced sensor rates, a seed, protocol
overrides); `run_headless` runs a whole session as a child process and returns the stored trials;
`truth_of_fall` reads the simulator's ground-truth fall start from a bag (`testkit.ground_truth.fall_start`).
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import yaml

from analysis.sources.bag import BagTopics, read_bag
from db.store import Store
from testkit.ground_truth import BASE_TOPIC, fall_start

REPO = Path(__file__).resolve().parent.parent
RATES = {"joint_states": 100.0, "wrench": 200.0, "imu": 100.0}  # light on a shared machine; GT at 100 Hz
MAX_SILENCE = 3.0  # s: a simulator starved of CPU by other work on the machine is not a lost link


def small_sim_config(tmp: Path, seed: int, protocol: dict | None = None, **sim) -> Path:
    """`sim-small` walking 1 m (or `protocol` overrides), at `RATES`, with `seed` and `sim` overrides, and a
    link-loss limit of `MAX_SILENCE` on every sensor."""
    data = yaml.safe_load((REPO / "configs" / "robots" / "sim-small.yaml").read_text())
    for role in ("joint_states", "left_wrench", "right_wrench", "imu"):
        data["topics"][role]["max_silence"] = MAX_SILENCE
    data["model"]["file"] = str((REPO / "configs" / "robots" / data["model"]["file"]).resolve())
    data["protocol"] = {**data.get("protocol", {}), "distance": 1.0, **(protocol or {})}
    data["sim"] = {**data.get("sim", {}), "seed": seed, "rates": dict(RATES), **sim}
    path = tmp / "sim-small-test.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def run_headless(config: Path, env: dict, data_dir: Path, log: Path, speed: float = 2.0, timeout: float = 1200.0):
    """Run one whole headless session against its own simulator; returns (session id, trials) from the database."""
    env = {**env, "I3SA_DATA_DIR": str(data_dir)}
    with log.open("w") as out:
        proc = subprocess.Popen([sys.executable, "-m", "conductor.cli", "run", "--robot", str(config), "--operator",
                                 "pytest", "--headless", "--auto", "--with-sim", "--sim-speed", str(speed),
                                 "--no-analysis"], env=env, stdout=out, stderr=subprocess.STDOUT, cwd=REPO)
        try:
            rc = proc.wait(timeout=timeout)
        finally:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=30)
    assert rc == 0, log.read_text()
    store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}")
    try:
        [session] = store.list_sessions()
        return session.id, store.trials(session.id)
    finally:
        store.close()


def truth_of_fall(bag: Path) -> float | None:
    """Where the simulator's fall starts in a recorded bag, on the analysis time base (s)."""
    trial = read_bag(bag, BagTopics(extras=(BASE_TOPIC,)), None, rate=None)
    return fall_start(trial)
