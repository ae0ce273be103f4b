"""Fall detector: tipping-time error on 20 falls of the real simulator, in the bags and in their EUROBENCH export.

Headless sessions (`i3sa run --with-sim --headless --auto`, speed 2) of sim-small at a single level of 30 % with
a capability of 10 %: every trial falls, in one of its first three steps, and a session of N + 2 attempts
concludes after its N-th fall. Each bag is analysed alone (`analysis.pipeline`), and each fall run of the
session's export as a CSV folder; the tipping time is compared with the simulator's ground truth
(`testkit.ground_truth.fall_start`: where its true base starts to rotate). Target (issue 11): within 0.2 s.

A bag whose sensor streams end more than `DAMAGE_S` apart (messages lost between the simulator and the recorder
on a starved machine, issue 10) is a damaged recording, not a detector case: it is counted and replaced by a
fall of another session. `BENCH_FALLS_DIR=DIR` keeps the sessions there.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FALLS = 20
TARGET = 0.2
DAMAGE_S = 0.5
MAX_SESSIONS = 4


def damaged(bag: Path) -> str | None:
    """Why a bag's required streams do not cover the same span (> DAMAGE_S apart at either end), None if they do."""
    from analysis.sources.bag import BagTopics, read_streams

    streams = read_streams(bag, BagTopics(), None).streams
    firsts = {role: s.stamps[0] * 1e-9 for role, s in streams.items()}
    lasts = {role: s.stamps[-1] * 1e-9 for role, s in streams.items()}
    late = [r for r, t in firsts.items() if t - min(firsts.values()) > DAMAGE_S]
    short = [r for r, t in lasts.items() if max(lasts.values()) - t > DAMAGE_S]
    if not (late or short):
        return None
    return ", ".join([f"{r} starts {firsts[r] - min(firsts.values()):.2f} s late" for r in late]
                     + [f"{r} ends {max(lasts.values()) - lasts[r]:.2f} s early" for r in short])


def errors(falls, results, truth, what: str):
    """Tipping time minus ground truth (s) of every fall that has both; the others are named."""
    import numpy as np

    out = []
    for trial, result in zip(falls, results, strict=True):
        if result.tipping_time is None or truth[trial.id] is None:
            print(f"  {what} of trial {trial.id}: tipping {result.tipping_time}, truth {truth[trial.id]} "
                  f"({result.fall_detail}; {'; '.join(result.warnings)}) [{result.source}]")
            continue
        out.append(result.tipping_time - truth[trial.id])
    return np.asarray(out)


def session_falls(tmp: Path, k: int, wanted: int, env: dict):
    """One session of `wanted` falls: (config, its falls whose bags are whole, their export folders, the others)."""
    from conductor.results.eurobench.dataset import export_session
    from db.store import Store
    from testkit.sim_sessions import run_headless, small_sim_config

    folder = tmp / f"session{k}"
    folder.mkdir(parents=True, exist_ok=True)
    protocol = {"start_ratio": 0.30, "max_ratio": 0.30, "attempts_per_level": wanted + 2}
    config = small_sim_config(folder, seed=k + 1, protocol=protocol, capability=0.10)
    data_dir = folder / "data"
    data_dir.mkdir(exist_ok=True)
    session_id, trials = run_headless(config, env, data_dir, folder / "conductor.log", timeout=3600)
    falls = [t for t in trials if t.outcome == "fall"]
    whole, broken = [], []
    for t in falls:
        why = damaged(Path(t.bag_path))
        if why:
            print(f"  damaged recording, trial {t.id}: {why}")
            broken.append(t)
        else:
            whole.append(t)
    print(f"session {session_id}: {len(trials)} trials, {len(falls)} falls, {len(falls) - len(whole)} damaged")
    store = Store.open(f"sqlite:///{data_dir / 'i3sa.db'}")
    try:
        export = export_session(store, session_id, folder / "dataset", workers=2)
    finally:
        store.close()
    runs = {r.trial_id: r.reference_folder for r in export.runs}
    return config, whole, [runs[t.id] for t in whole], broken


def main() -> int:
    sys.path.insert(0, str(ROOT))
    import numpy as np

    from analysis.pipeline import analyze_paths
    from testkit.sim_sessions import truth_of_fall

    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_STATIC_PEERS="127.0.0.1",
               ROS_DOMAIN_ID=str(170 + os.getpid() % 60), PYTHONUNBUFFERED="1")
    env.pop("ROS_LOCALHOST_ONLY", None)
    keep = os.environ.get("BENCH_FALLS_DIR")
    bag_err, csv_err, broken_err, detected, damaged_count, count = [], [], [], 0, 0, 0
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(keep or tmp_name)
        for k in range(MAX_SESSIONS):
            if count >= FALLS:
                break
            config, falls, folders, bad = session_falls(tmp, k, FALLS - count, env)
            falls, folders = falls[: FALLS - count], folders[: FALLS - count]
            damaged_count += len(bad)
            for t in bad:  # for the record: what the detector makes of the damaged ones
                try:
                    (result,), _ = analyze_paths([t.bag_path], str(config), workers=1)
                    broken_err += list(errors([t], [result], {t.id: truth_of_fall(Path(t.bag_path))}, "damaged bag"))
                except ValueError as exc:  # too damaged to read
                    print(f"  damaged bag of trial {t.id} not analysed: {exc}")
            truth = {t.id: truth_of_fall(Path(t.bag_path)) for t in falls}
            results, _ = analyze_paths([t.bag_path for t in falls], str(config), workers=2)
            csv_results, _ = analyze_paths(folders, str(config), workers=2)
            bag_err += list(errors(falls, results, truth, "bag"))
            csv_err += list(errors(falls, csv_results, truth, "export"))
            detected += sum(r.detected_outcome == "fall" for r in results)
            count += len(falls)
    bag_err, csv_err = np.asarray(bag_err), np.asarray(csv_err)
    for name, err in (("bags", bag_err), ("export", csv_err), ("damaged bags, not counted", np.asarray(broken_err))):
        if err.size:
            print(f"tipping time - ground truth ({name}, {err.size} falls): mean {err.mean() * 1000:+.1f} ms, "
                  f"mean |e| {np.abs(err).mean() * 1000:.1f} ms, max |e| {np.abs(err).max() * 1000:.1f} ms")
    print(f"detected as falls from the data alone: {detected} of {count}; damaged recordings replaced: "
          f"{damaged_count}")
    ok = (count == FALLS and detected == FALLS and bag_err.size == csv_err.size == FALLS
          and max(np.abs(bag_err).max(), np.abs(csv_err).max()) < TARGET)
    print("OK" if ok else f"FAILED (target: {FALLS} falls, all detected, |error| < {TARGET} s)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
