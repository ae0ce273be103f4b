"""Done-when of the results issue: two simulated robots, two headless sessions each, analysed on conclusion, ranked.

sim-reemc (capability 0.38) and sim-small (0.28) run `i3sa run --headless --auto --with-sim` at 5x on a 1 m walk
with reduced sensor rates (test configs in tmp_path). `fall_steepness` is raised so that the seeded fall draw
follows the capability sharply (the default 60 gives a 14 % fall chance per trial at 35 % for a 38 % robot):
sim-reemc must pass 20..35 % and fall at 40 %, sim-small pass 20, 25 % and fall at 30 %.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conductor.results.result_keys import RUN_OK, RUN_RUNNING
from db.store import Store
from tests.cli_run import i3sa

pytestmark = [pytest.mark.ros, pytest.mark.slow]
REPO = Path(__file__).resolve().parent.parent
RATES = "{joint_states: 50, wrench: 100, imu: 50}"


def short_config(tmp_path: Path, name: str) -> Path:
    text = (REPO / "configs" / "robots" / f"{name}.yaml").read_text()
    text = text.replace("file: models/", f"file: {REPO / 'configs' / 'robots' / 'models'}/")
    text = text.replace("protocol:\n", "protocol:\n  distance: 1.0\n")
    text = text.replace("sim:\n", f"sim:\n  rates: {RATES}\n  fall_steepness: 400\n")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def wait_for_analyses(url: str, count: int, timeout: float = 600.0) -> list:
    deadline = time.monotonic() + timeout
    while True:
        store = Store.open(url)
        try:
            runs = [store.analysis_runs(s.id) for s in store.list_sessions()]
        finally:
            store.close()
        done = [r for r in runs if r and all(x.status != RUN_RUNNING for x in r)]
        if len(done) == count or time.monotonic() > deadline:
            return runs
        time.sleep(2.0)


def test_two_sim_robots_rank_as_their_capabilities_imply(tmp_path, ros_env):
    data = tmp_path / "data"
    env = {**ros_env, "I3SA_DATA_DIR": str(data)}
    env.pop("I3SA_DATABASE_URL", None)
    for name in ("sim-small", "sim-reemc"):
        config = short_config(tmp_path, name)
        for k in range(2):
            log = tmp_path / f"{name}-{k}.log"
            with log.open("w") as out:
                rc = subprocess.run([sys.executable, "-m", "conductor.cli", "run", "--robot", str(config),
                                     "--operator", "pytest", "--with-sim", "--sim-speed", "5", "--headless", "--auto"],
                                    env=env, stdout=out, stderr=subprocess.STDOUT, timeout=900).returncode
            assert rc == 0, log.read_text()[-3000:]
    url = f"sqlite:///{data / 'i3sa.db'}"
    runs = wait_for_analyses(url, 4)
    assert len(runs) == 4 and all(r and r[-1].status == RUN_OK for r in runs), [
        [(x.status, x.message) for x in r] for r in runs]
    ranked = i3sa("rank", "--json", env=env)
    assert ranked.returncode == 0, ranked.stderr
    result = json.loads(ranked.stdout)
    robots = result["robots"]
    assert [(r["robot"], r["sessions"], round(r["highest_ratio"], 2)) for r in robots] == [
        ("sim-reemc", 2, 0.35), ("sim-small", 2, 0.25)]
    assert result["common_ratio"] == pytest.approx(0.25)
    assert all(r["margins"]["min_d_bc_per_leg"] is not None for r in robots)
    assert os.path.isdir(data / "sessions")


def test_a_headless_session_on_postgresql_is_analysed_queried_and_ranked(tmp_path, ros_env):
    """`I3SA_DATABASE_URL` at a real PostgreSQL: migrations, the conductor, the analysis and the queries all use it."""
    from db_urls import postgres_database

    with postgres_database() as url:
        env = {**ros_env, "I3SA_DATA_DIR": str(tmp_path / "data"), "I3SA_DATABASE_URL": url}
        config = short_config(tmp_path, "sim-small")
        log = tmp_path / "run.log"
        with log.open("w") as out:
            rc = subprocess.run([sys.executable, "-m", "conductor.cli", "run", "--robot", str(config), "--operator",
                                 "pytest", "--with-sim", "--sim-speed", "5", "--headless", "--auto"],
                                env=env, stdout=out, stderr=subprocess.STDOUT, timeout=900).returncode
        assert rc == 0, log.read_text()[-3000:]
        runs = wait_for_analyses(url, 1)
        assert runs and runs[0] and runs[0][-1].status == RUN_OK
        shown = i3sa("show", "latest", "--json", env=env)
        detail = json.loads(shown.stdout)
        assert detail["summary"]["highest_ratio"] == pytest.approx(0.25)
        assert [round(r["ratio"], 2) for r in detail["table2"]][:2] == [0.2, 0.25]
        assert detail["table2"][0]["mean"]["min_d_bp"] > 0  # the CoP stays inside the support while walking
        falls = i3sa("trials", "--outcome", "fall", "--json", env=env)
        assert [round(t["ratio"], 2) for t in json.loads(falls.stdout)] == [0.3]
        ranked = i3sa("rank", "--json", env=env)
        assert [r["robot"] for r in json.loads(ranked.stdout)["robots"]] == ["sim-small"]
