"""One bad trial never fails a session: `i3sa analyze --session`, `report` and `export` leave a refused trial out,
name it and why, and go on (exit status 1); a failed export leaves no partial dataset behind.

Real parts: synthetic walking bags written as real rosbag2 files (one of them damaged as a broken recording
would be: its left wrench stream stops half-way), a real SQLite store, the `i3sa` CLI in its own process (the
analysis and the export in their process pools).
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
import yaml

from conductor.results.eurobench.output_dir import check_output, whole_directory
from conductor.results.ranking import latest_run
from conductor.results.session_analysis import stored_levels, stored_trials
from db.store import Store
from robot_config import load_robot_config
from testkit import synthetic_trial as st
from tests.cli_run import i3sa as in_process
from tests.test_cli import PYTHON_NAMES

HALF_WRENCH = "/left_ankle_ft covers 0.00..6.00 s but /joint_states 0.00..12.00 s"


def _half_left_wrench(name, stamps, rows):
    return (stamps[: len(stamps) // 2], rows[: len(rows) // 2]) if name == "/left_ankle_ft" else (stamps, rows)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A stored session of three successes at 25 %, the second one's recording damaged; its database URL."""
    folder = tmp_path_factory.mktemp("refused")
    config = st.write_config(folder)
    loaded = load_robot_config(config)
    url = f"sqlite:///{folder / 'i3sa.db'}"
    store = Store.open(url)
    robot = store.robot_for_config(loaded.config.name, config.read_text(), str(config), loaded.config.leg_length,
                                   loaded.config.mass)
    session = store.create_session(robot.id, "ada")
    ids = []
    for k in range(3):
        bag = folder / f"bag{k}"
        st.write_bag(bag, duration=12.0, mutate=_half_left_wrench if k == 1 else None)
        trial = store.create_trial(session.id, level_index=1, ratio=0.25, step_length=0.25 * loaded.config.leg_length,
                                   step_count=10, step_time=1.0, attempt=k + 1, trial_number=k + 1)
        store.update_trial(trial.id, state="reset", outcome="success", bag_path=str(bag))
        ids.append(trial.id)
    store.update_session(session.id, state="concluded", highest_ratio=0.25, ended_ratio=0.25, ended_attempt=3)
    store.close()
    return folder, url, session.id, ids


def i3sa(url: str, folder: Path, *argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, I3SA_DATABASE_URL=url, I3SA_DATA_DIR=str(folder / "data"))
    return in_process(*argv, env=env)


@pytest.fixture(scope="module")
def analysed(recorded):
    folder, url, session_id, ids = recorded
    return recorded, i3sa(url, folder, "analyze", "--session", session_id)


@pytest.mark.slow
def test_analyze_session_leaves_the_refused_trial_out_and_names_it(analysed):
    (folder, url, session_id, ids), done = analysed
    assert done.returncode == 1, done.stderr
    assert not PYTHON_NAMES.search(done.stderr + done.stdout), done.stderr
    (line,) = [ln for ln in done.stderr.splitlines() if "refused" in ln]
    assert line.startswith(f"i3sa analyze: refused: trial {ids[1]} (success at 25 %): {folder / 'bag1'}: "
                           f"{HALF_WRENCH}"), line
    assert f"2 trials, 1 levels, 1 refused (trial {ids[1]})" in done.stdout
    with Store.open(url, readonly=True) as store:
        run = latest_run(store.analysis_runs(session_id))
        trials = {t.trial_id: t for t in stored_trials(run.results)}
        (level,) = stored_levels(run.results)
    assert HALF_WRENCH in trials[ids[1]].refused and not trials[ids[0]].refused and not trials[ids[2]].refused
    assert level.cycles == 6  # the two good 12 s walks, 3 cycles each


@pytest.mark.slow
def test_report_leaves_the_refused_trial_out_and_names_it(analysed, tmp_path):
    (folder, url, session_id, ids), _ = analysed
    done = i3sa(url, folder, "report", session_id, "--out", str(tmp_path / "report"))
    assert done.returncode == 1, done.stderr
    assert not PYTHON_NAMES.search(done.stderr), done.stderr
    assert f"i3sa report: left out: trial {ids[1]} (success at 25 %): " in done.stderr and HALF_WRENCH in done.stderr
    table2 = (tmp_path / "report" / "table2.md").read_text()
    assert "Left out (the analysis refused their recordings):" in table2 and f"- trial {ids[1]} " in table2
    assert (tmp_path / "report" / "d_bc.png").is_file()


@pytest.mark.slow
def test_export_leaves_the_refused_trial_out_and_names_it(analysed, tmp_path):
    (folder, url, session_id, ids), _ = analysed
    out = tmp_path / "dataset"
    done = i3sa(url, folder, "export", session_id, "--out", str(out))
    assert done.returncode == 1, done.stderr
    assert not PYTHON_NAMES.search(done.stderr), done.stderr
    assert f"i3sa export: left out: trial {ids[1]} (success at 25 %): " in done.stderr and HALF_WRENCH in done.stderr
    index = yaml.safe_load((out / "index.yaml").read_text())
    assert [(r["condition"], r["run"], r["trial_id"]) for r in index["runs"]] == [(1, 1, ids[0]), (1, 2, ids[2])]
    (refused,) = index["refused"]
    assert refused["trial_id"] == ids[1] and HALF_WRENCH in refused["reason"]
    assert sorted(p.name for p in (out / "eb_hum_bench").iterdir() if p.is_dir()) == ["cond_1_run_1", "cond_1_run_2"]
    assert len(list(out.glob("cond_1_run_*_jointStates.csv"))) == 2 and not list(out.glob(".*"))
    assert [p.name for p in tmp_path.iterdir()] == ["dataset"]  # no partial or old directory beside it


def test_an_export_that_fails_leaves_nothing_behind(tmp_path):
    folder = tmp_path / "robot"
    folder.mkdir()
    config = st.write_config(folder)
    loaded = load_robot_config(config)
    url = f"sqlite:///{tmp_path / 'i3sa.db'}"
    with Store.open(url) as store:
        robot = store.robot_for_config(loaded.config.name, config.read_text(), str(config), loaded.config.leg_length,
                                       loaded.config.mass)
        session = store.create_session(robot.id, "ada")
        for k in range(2):
            st.write_bag(tmp_path / f"bag{k}", duration=12.0, mutate=_half_left_wrench)
            trial = store.create_trial(session.id, level_index=1, ratio=0.25, step_length=0.2, step_count=10,
                                       step_time=1.0, attempt=k + 1, trial_number=k + 1)
            store.update_trial(trial.id, state="reset", outcome="success", bag_path=str(tmp_path / f"bag{k}"))
    before = sorted(p.name for p in tmp_path.iterdir())
    done = i3sa(url, tmp_path, "export", session.id, "--out", str(tmp_path / "dataset"), "--workers", "2")
    assert done.returncode == 2 and not PYTHON_NAMES.search(done.stderr), done.stderr
    assert done.stderr.count(HALF_WRENCH) == 2 and "no trial could be exported" in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "data") == before  # no dataset, no .partial


def test_the_output_directory_is_replaced_only_when_whole(tmp_path):
    out = tmp_path / "dataset"
    with whole_directory(out) as partial:
        (partial / "index.yaml").write_text("runs: []\n")
        (partial / "first.csv").write_text("1\n")
    assert sorted(p.name for p in out.iterdir()) == ["first.csv", "index.yaml"]
    with pytest.raises(OSError, match="disk full"):
        with whole_directory(out) as partial:
            (partial / "second.csv").write_text("2\n")
            raise OSError(28, "disk full")
    assert sorted(p.name for p in out.iterdir()) == ["first.csv", "index.yaml"]  # the previous export untouched
    with whole_directory(out) as partial:
        (partial / "index.yaml").write_text("runs: []\n")
    assert [p.name for p in out.iterdir()] == ["index.yaml"] and [p.name for p in tmp_path.iterdir()] == ["dataset"]
    assert oct(out.stat().st_mode & 0o777) == oct(0o777 & ~_umask())
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "mine.txt").write_text("keep me")
    assert "is not empty and not an i3sa export" in check_output(tmp_path / "notes")
    assert check_output(out) is None and check_output(tmp_path / "new") is None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@pytest.mark.slow
def test_the_operator_apps_analysis_job_is_done_and_names_the_refused_trial(recorded, data_dir):
    """What the summary and the reset dialog show: analysis done, which trial was refused and why; no figures for it."""
    from conductor.results.analysis_service import analysis_log_path, start_background_analysis
    from conductor.tui.services.analysis_job import run_analysis
    from conductor.tui.services.trial_analysis import trial_figures

    folder, url, session_id, ids = recorded
    env = dict(os.environ, I3SA_DATABASE_URL=url)
    with Store.open(url) as store:
        outcome = run_analysis(store, session_id, "synthetic-biped", lambda _elapsed: None,
                               start=lambda sid: start_background_analysis(sid, env=env))
        assert outcome.ok and outcome.message.startswith("analysis done: 1 level(s)"), outcome.message
        assert f"; trial {ids[1]} refused: {folder / 'bag1'}: {HALF_WRENCH}" in outcome.message
        assert not PYTHON_NAMES.search(outcome.message)
        assert trial_figures(store, session_id, ids[1]) is None and trial_figures(store, session_id, ids[0]) is not None
    assert analysis_log_path(session_id).is_relative_to(data_dir)
