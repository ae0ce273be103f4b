"""Analysis speed: one 25 s trial (sim and synthetic bags at default rates, REEM-C CSV) vs merely reading it; a 20-trial session.

Targets (issue 6): < 2 s per 25 s trial on one core, < 20 s for a 20-trial session on both cores. Bags: a
`sim-reemc` walk recorded offline as `sim.node` publishes it (`benchmarks.sim_recording`, 22 joints), and the
synthetic 12-joint biped (`testkit.synthetic_trial`); both at joint states 500 Hz, wrenches 1 kHz, IMU 500 Hz,
without a base pose (reconstructed from IMU + stance kinematics). The session is 20 copies of the sim trial.
"""

from __future__ import annotations

import os
import resource
import shutil
import tempfile
import time
from functools import partial
from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from analysis.pipeline import AnalysisSettings, analyze_paths, analyze_trial, load_model
from analysis.sources.csv_folder import read_csv_folder
from analysis.sources.mcap_records import read_messages
from robot_config import load_robot_config
from testkit import synthetic_trial as st
from testkit.shared_data import SHARED_DATA

REEMC = SHARED_DATA / "tests"
TOPICS = ("/joint_states", "/left_ankle_ft", "/right_ankle_ft", "/base_imu")


def best_of(fn, repeat: int = 3) -> float:
    """The fastest of `repeat` wall-clock timings of fn() (s)."""
    return min(timed(fn)[0] for _ in range(repeat))


def timed(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of one fn() call; CPU time is what the call costs when the machine is shared."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def children_cpu() -> float:
    """CPU seconds used so far by finished child processes (the session's workers)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def read_raw(path: Path) -> int:
    """Iterate every message of a bag without deserialising (the floor of any bag analysis)."""
    count = 0
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for _ in reader.messages():
            count += 1
    return count


def bag_figures(label: str, bag: Path, loaded, model) -> None:
    """Print raw-read and analysis times of one bag at the default 200 Hz and at the 1 kHz wrench time base."""
    raw = best_of(lambda: read_raw(bag))
    scan = best_of(lambda: read_messages(sorted(bag.glob("*.mcap")), TOPICS))
    print(f"{label}: read raw messages {raw:.3f} s (rosbags, all topics); MCAP scan of the 4 sensor topics {scan:.3f} s")
    for name, settings in (("200 Hz analysis rate (default)", AnalysisSettings()),
                           ("1 kHz wrench time base", AnalysisSettings(rate=None))):
        wall, cpu = min(timed(partial(analyze_trial, bag, loaded, model, settings)) for _ in range(2))
        print(f"{label}: analyse, {name}: {wall:.3f} s wall, {cpu:.3f} s CPU ({wall / raw:.1f}x raw read; target < 2 s)")


def main() -> int:
    """Run every measurement and print the figures; returns 0."""
    work = Path(tempfile.mkdtemp(prefix="i3sa-bench-"))
    try:
        config = st.write_config(work)
        loaded = load_robot_config(config)
        model = load_model(loaded)
        bag = work / "synthetic"
        st.write_bag(bag, duration=25.0, custom={"ratio": "0.25", "outcome": "success"})
        bag_figures("synthetic 25 s bag (12 joints)", bag, loaded, model)

        session_bag, session_config = bag, config
        try:
            from benchmarks.sim_recording import write_sim_bag
        except ImportError:
            print("sim bag: sim package not importable, skipped (the session uses the synthetic bag)")
        else:
            sim_loaded = load_robot_config("sim-reemc")
            t0 = time.perf_counter()
            sim_bag = work / "sim"
            duration = write_sim_bag(sim_bag, sim_loaded, nsteps=21)
            print(f"sim-reemc walk, 21 steps ({duration:.1f} s): generated and recorded in {time.perf_counter() - t0:.1f} s")
            t0 = time.perf_counter()
            sim_model = load_model(sim_loaded)
            print(f"model load (sim_biped.urdf): {time.perf_counter() - t0:.3f} s")
            bag_figures(f"sim {duration:.1f} s bag (22 joints)", sim_bag, sim_loaded, sim_model)
            session_bag, session_config = sim_bag, sim_loaded.path

        folder = REEMC / "input" / "2021_02_19" / "14" / "1"
        lua = REEMC / "reemc_conf" / "reemc.lua"
        if folder.is_dir() and lua.is_file():
            reemc = load_robot_config("reemc")
            t0 = time.perf_counter()
            reemc_model = load_model(reemc, lua)
            print(f"model load (REEM-C reemc.lua): {time.perf_counter() - t0:.3f} s")
            raw_csv = best_of(lambda: read_csv_folder(folder, reemc_model.joint_names))
            t = best_of(lambda: analyze_trial(folder, reemc, reemc_model, AnalysisSettings(ratio=0.35)))
            print(f"REEM-C CSV 14/1 (17.6 s, 50 Hz, 102 joints): read {raw_csv:.3f} s, analyse {t:.3f} s "
                  f"({t / raw_csv:.1f}x read)")
        else:
            print("REEM-C CSV: data not present, skipped")

        paths = [session_bag]
        for k in range(1, 20):
            copy = work / f"trial_{k:02d}"
            shutil.copytree(session_bag, copy)
            paths.append(copy)
        cores = len(os.sched_getaffinity(0))
        start, cpu0 = time.perf_counter(), children_cpu()
        trials, levels = analyze_paths(paths, str(session_config), workers=cores)
        session, cpu = time.perf_counter() - start, children_cpu() - cpu0
        print(f"20-trial session ({session_bag.name} bags) on {cores} cores: {session:.2f} s wall, workers' CPU "
              f"{cpu:.2f} s = {cpu / cores:.2f} s per core ({session / 20:.2f} s per trial; target < 20 s), "
              f"{sum(t.cycles for t in trials)} cycles; load average {os.getloadavg()[0]:.1f}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
