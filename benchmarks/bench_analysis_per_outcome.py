"""Analysis as you go: CPU of the background analysis after each outcome, at trial 1 and at trial 20 of a session.

A session of 20 synthetic 12 s trials is stored one trial at a time; after each, `i3sa analyze --session` runs
as the TUI starts it (its own process), and its CPU (user + system, from the child's rusage) is read. With each
trial analysed once (`conductor.results.trial_cache`) the cost stays flat; without the cache (a fresh cache
directory for every run) it grows with the session. Run: `make bench BENCH=analysis_per_outcome`.
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from db.store import Store
from robot_config import load_robot_config
from testkit import synthetic_trial as st

TRIALS = 20


def child_cpu(args: list[str], env: dict[str, str]) -> float:
    """CPU seconds (user + system) one child command took."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(args, env=env, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(done.stderr)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def session_costs(folder: Path, bag: Path, config: Path, fresh_cache: bool) -> list[float]:
    """CPU of the analysis after each of the session's outcomes."""
    data = folder / ("fresh" if fresh_cache else "cached")
    data.mkdir()
    env = dict(os.environ, I3SA_DATA_DIR=str(data))
    env.pop("I3SA_DATABASE_URL", None)
    store = Store.open(f"sqlite:///{data / 'i3sa.db'}")
    loaded = load_robot_config(config)
    robot = store.robot_for_config(loaded.config.name, config.read_text(), str(config), loaded.config.leg_length,
                                   loaded.config.mass)
    session = store.create_session(robot.id, "bench")
    costs = []
    for k in range(TRIALS):
        copy = data / "bags" / f"t{k}"
        shutil.copytree(bag, copy)
        trial = store.create_trial(session.id, level_index=0, ratio=0.2, step_length=0.2 * loaded.config.leg_length,
                                   step_count=10, step_time=1.0, attempt=k + 1, trial_number=k + 1)
        store.update_trial(trial.id, state="reset", outcome="success", bag_path=str(copy))
        if fresh_cache:  # only the two ends: every run in between would analyse the whole session again
            if k + 1 not in (1, TRIALS):
                continue
            shutil.rmtree(data / "cache", ignore_errors=True)
        costs.append(child_cpu([sys.executable, "-m", "conductor.cli", "analyze", "--session", session.id], env))
    store.close()
    return costs


def main() -> int:
    """Run the benchmark; returns 0 (it measures, it does not judge)."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        config = st.write_config(folder)
        bag = folder / "bag"
        st.write_bag(bag, duration=12.0, custom={"ratio": "0.20", "outcome": "success"})
        cached = session_costs(folder, bag, config, fresh_cache=False)
        fresh = session_costs(folder, bag, config, fresh_cache=True)
    print(f"analysis CPU after an outcome, each trial analysed once: trial 1 {cached[0]:.2f} s, trial {TRIALS} "
          f"{cached[-1]:.2f} s (ratio {cached[-1] / cached[0]:.2f})", flush=True)
    print(f"without the trial cache (every trial again):         trial 1 {fresh[0]:.2f} s, trial {TRIALS} "
          f"{fresh[-1]:.2f} s (ratio {fresh[-1] / fresh[0]:.2f})", flush=True)
    print(f"at trial {TRIALS}: cached / uncached = {cached[-1] / fresh[-1]:.2f}", flush=True)
    return 0
