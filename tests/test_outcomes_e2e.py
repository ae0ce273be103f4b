"""A headless session against the real simulator: every bag analysed alone tells the database's outcome; the fall's
tipping time agrees with the simulator's ground truth, in the bag and in its EUROBENCH export.

sim-small (capability 0.28) walking 1 m at speed 2 with reduced sensor rates; seed 11 draws three successes at
20 %, then at 25 % a success and a fall in the second step (the protocol then concludes). A link loss on a busy
machine adds an aborted trial and shifts the draws: the checks hold for whatever the session recorded.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from testkit.sim_sessions import REPO, run_headless, small_sim_config, truth_of_fall
from tests.cli_run import i3sa

pytestmark = [pytest.mark.ros, pytest.mark.slow]
TOLERANCE = 0.2  # s, issue 11


def analyze(config: Path, paths, *extra: str) -> dict:
    out = i3sa("analyze", *map(str, paths), "--robot", str(config), "--json", "--workers", "2", *extra, cwd=REPO)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    import os

    tmp = tmp_path_factory.mktemp("outcomes-e2e")
    config = small_sim_config(tmp, seed=11)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    data_dir = tmp / "data"
    data_dir.mkdir()
    session_id, trials = run_headless(config, env, data_dir, tmp / "conductor.log")
    return tmp, config, env, data_dir, session_id, trials


def test_every_bag_alone_gives_the_outcome_the_database_holds(session):
    tmp, config, _env, _data, _sid, trials = session
    recorded = [t for t in trials if t.bag_path and Path(t.bag_path, "metadata.yaml").is_file()]
    assert [t.outcome for t in recorded][-1] == "fall"
    doc = analyze(config, [t.bag_path for t in recorded])
    pairs = [(t.outcome, r["outcome"], r["outcome_source"]) for t, r in zip(recorded, doc["trials"], strict=True)]
    print("\nbag alone vs database:", ", ".join(f"{a}={b}" for a, b, _ in pairs))
    assert all(db == alone and source == "events" for db, alone, source in pairs), pairs
    levels = {round(lv["ratio"], 2): lv for lv in doc["levels"]}
    successes = {}
    for t in recorded:
        successes[round(t.ratio, 2)] = successes.get(round(t.ratio, 2), 0) + (t.outcome == "success")
    for ratio, level in levels.items():
        pooled = [r for r, t in zip(doc["trials"], recorded, strict=True) if round(t.ratio, 2) == ratio and t.outcome == "success"]
        assert level["cycles"] == sum(r["cycles"] for r in pooled), ratio  # aborted trials are not pooled
        assert len(pooled) == successes[ratio]


def test_the_fall_tips_when_the_simulator_says_in_the_bag_and_in_its_export(session):
    tmp, config, env, data_dir, session_id, trials = session
    [fall] = [t for t in trials if t.outcome == "fall"]
    truth = truth_of_fall(Path(fall.bag_path))
    assert truth is not None
    bag = analyze(config, [fall.bag_path])
    (trial,) = bag["trials"]
    assert trial["detected_outcome"] == "fall" and trial["warnings"] == []
    bag_error = trial["tipping_time"] - truth

    out = tmp / "dataset"
    export = i3sa("export", session_id, "--out", str(out), env={**env, "I3SA_DATA_DIR": str(data_dir)}, cwd=REPO)
    assert export.returncode == 0, export.stderr
    index = yaml.safe_load((out / "index.yaml").read_text())
    [entry] = [r for r in index["runs"] if r["trial_id"] == fall.id]
    folder = out / "eb_hum_bench" / f"cond_{entry['condition']}_run_{entry['run']}"
    alone = analyze(config, [folder])["trials"][0]
    assert (alone["outcome"], alone["outcome_source"]) == ("fall", "index")
    csv_error = alone["tipping_time"] - truth
    print(f"\ntipping time - ground truth: bag {bag_error * 1000:+.0f} ms, export {csv_error * 1000:+.0f} ms")
    assert abs(bag_error) < TOLERANCE and abs(csv_error) < TOLERANCE

    level = [r for r in index["runs"] if r["condition"] == entry["condition"]]
    folders = [out / "eb_hum_bench" / f"cond_{r['condition']}_run_{r['run']}" for r in level]
    doc = analyze(config, folders)  # the fall level's runs: its successful statistics and its fall entry
    (csv_level,) = doc["levels"]
    assert csv_level["fall"] is not None and csv_level["fall"]["source"] == str(folder)
    assert abs(csv_level["fall"]["tipping_time"] - truth) < TOLERANCE
    assert csv_level["cycles"] == sum(t["cycles"] for t in doc["trials"] if t["outcome"] == "success")
    assert [t["outcome"] for t in doc["trials"]] == [r["outcome"] for r in level]
