"""run_i3sa (the reference-PI mode) on REEM-C run 14/1 vs i3sa's own analysis of the same run, in one process.

Target (issue 26): within 2x. Both sides are what their commands do for one run, best of 3 wall-clock timings
(CPU time beside it, since the machine may be shared): run_i3sa reads robot.yaml, the Lua model and the nine
inputs, splits the run, evaluates the model and writes the 106 files; i3sa loads the `reemc` config's model and
analyses the folder (`analysis.pipeline.analyze_trial`, level 0.35). Each side's model load is shown apart too.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from analysis.eurobench_pi.run import run_i3sa
from analysis.eurobench_pi.run_inputs import RunFiles
from analysis.model import eb_hum_bench_soles, load_robot_model
from analysis.pipeline import AnalysisSettings, analyze_trial, load_model
from analysis.sources.csv_folder import folder_files
from robot_config import load_robot_config
from testkit.shared_data import SHARED_DATA

DATA = SHARED_DATA / "tests"
RUN = DATA / "input" / "2021_02_19" / "14" / "1"
TARGET = 2.0


def timed(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of one fn() call."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def best(fn, repeat: int = 3) -> tuple[float, float]:
    """The fastest (by wall clock) of `repeat` timings."""
    return min((timed(fn) for _ in range(repeat)), key=lambda t: t[0])


def main() -> int:
    """Print both timings and their ratio; returns 1 when run_i3sa is slower than the target ratio."""
    if not (RUN / "gaitEvents.yaml").is_file():
        print("REEM-C run 14/1: data not present, skipped")
        return 0
    lua, conf = DATA / "reemc_conf" / "reemc.lua", DATA / "reemc_conf" / "robot.yaml"
    files = RunFiles(conf, lua, folder_files(RUN))
    reemc = load_robot_config("reemc")
    work = Path(tempfile.mkdtemp(prefix="i3sa-bench-pi-"))
    try:
        pi_model, _ = best(lambda: load_robot_model(lua, *eb_hum_bench_soles(conf)))
        pi_wall, pi_cpu = best(lambda: run_i3sa(files, work / "out"))
        own_model, _ = best(lambda: load_model(reemc, lua))
        model = load_model(reemc, lua)
        settings = AnalysisSettings(ratio=0.35)
        analyse_wall, analyse_cpu = best(lambda: analyze_trial(RUN, reemc, model, settings))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    own_wall, own_cpu = own_model + analyse_wall, own_model + analyse_cpu
    ratio = pi_wall / own_wall
    print(f"run_i3sa 14/1 (881 samples, 108 DoF, 106 files): {pi_wall:.3f} s wall, {pi_cpu:.3f} s CPU "
          f"(model load {pi_model:.3f} s)")
    print(f"i3sa analysis of 14/1: {own_wall:.3f} s wall, {own_cpu:.3f} s CPU (model load {own_model:.3f} s + "
          f"analyze_trial {analyse_wall:.3f} s)")
    print(f"ratio run_i3sa / i3sa: {ratio:.2f}x wall, {pi_cpu / own_cpu:.2f}x CPU (target <= {TARGET:.0f}x)")
    return 0 if ratio <= TARGET else 1


if __name__ == "__main__":
    raise SystemExit(main())
