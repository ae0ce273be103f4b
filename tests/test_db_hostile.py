"""Database and output-folder faults of issue 29's table, each one line and exit status 2, nothing lost.

A store a newer i3sa wrote (a schema revision generated here), an installation without its migrations, a
mistyped database path (refused by the query commands, not created), and `export --out` at an empty path, a
file, a folder of other things, another session's export (replaced only with --force), an earlier export of the
same session (replaced: no stale run files stay), and an export that fails (the earlier export stays).
"""

from __future__ import annotations

import os
import sqlite3
from pathlib import Path

import pytest
import yaml
from session_rows import make_robot, make_session
from test_db_faults import one_line, run_cli

from conductor.cli import main
from db.store import Store
from robot_config import load_robot_config
from testkit import synthetic_trial as st

QUERIES = (["sessions"], ["trials"], ["show", "latest"], ["rank"], ["db", "current"], ["sessions", "--json"],
           ["report", "latest", "--out", "{tmp}/report"], ["export", "latest", "--out", "{tmp}/export"])


@pytest.fixture
def seeded(data_dir: Path) -> Path:
    store = Store.open()
    make_session(store, make_robot(store, "sim-reemc", 0.86), ["success", "fall"])
    store.close()
    return data_dir


@pytest.mark.parametrize("revision", ["0002", "9999", "a1b2c3d4e5f6"])
@pytest.mark.parametrize("argv", [*QUERIES, ["db", "upgrade"], ["analyze", "--session", "latest"]], ids=" ".join)
def test_a_store_of_a_newer_schema_is_one_line_naming_both_revisions(seeded, capsys, tmp_path, argv, revision):
    db = seeded / "i3sa.db"
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE alembic_version SET version_num = ?", (revision,))
    code, _, err = run_cli([a.format(tmp=tmp_path) for a in argv], capsys)
    assert code == 2
    line = one_line(err)
    assert f"schema revision {revision}" in line and "newest is 0001" in line and "newer i3sa" in line
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT version_num FROM alembic_version").fetchone() == (revision,)


@pytest.mark.parametrize("layout", ["none", "empty", "no versions"])
@pytest.mark.parametrize("argv", [["sessions"], ["db", "current"], ["db", "upgrade"], ["rank"]], ids=" ".join)
def test_missing_migrations_are_one_line(seeded, capsys, monkeypatch, tmp_path, layout, argv):
    fake = tmp_path / "migrations"
    if layout != "none":
        fake.mkdir()
    if layout == "no versions":
        (fake / "env.py").write_text("")
    monkeypatch.setattr("db.migrate.MIGRATIONS", fake)
    code, _, err = run_cli(argv, capsys)
    assert code == 2
    assert "migrations are missing" in one_line(err) and "reinstall i3sa" in err


@pytest.mark.parametrize("argv", QUERIES, ids=" ".join)
def test_a_mistyped_database_path_is_refused_by_queries_and_not_created(data_dir, monkeypatch, capsys, tmp_path, argv):
    typo = tmp_path / "no-such-dir" / "i3sa.bd"
    monkeypatch.setenv("I3SA_DATABASE_URL", f"sqlite:///{typo}")
    code, out, err = run_cli([a.format(tmp=tmp_path) for a in argv], capsys)
    assert code == 2, out
    assert f"no database at {typo}" in one_line(err) and "i3sa db upgrade" in err
    assert not typo.exists() and not typo.parent.exists()


def test_db_upgrade_makes_the_database_the_queries_then_read(data_dir, monkeypatch, capsys, tmp_path):
    path = tmp_path / "new" / "lab.db"
    monkeypatch.setenv("I3SA_DATABASE_URL", f"sqlite:///{path}")
    code, out, _ = run_cli(["db", "current", "--json"], capsys)
    assert code == 0 and '"exists": false' in out
    assert run_cli(["db", "upgrade"], capsys)[0] == 0 and path.is_file()
    assert run_cli(["sessions"], capsys)[:2] == (0, "no sessions\n")


@pytest.mark.parametrize("out", ["", "   "])
def test_export_out_must_name_a_directory(data_dir, capsys, out):
    with pytest.raises(SystemExit) as info:
        main(["export", "latest", "--out", out])
    assert info.value.code == 2
    assert "argument --out: expected a directory, got an empty path" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["export", "report"])
def test_out_at_an_existing_file_is_refused(seeded, capsys, tmp_path, command):
    target = tmp_path / "results.csv"
    target.write_text("keep me\n")
    code, _, err = run_cli([command, "latest", "--out", str(target)], capsys)
    assert code == 2
    assert f"--out {target} exists and is not a directory" in one_line(err)
    assert target.read_text() == "keep me\n"


@pytest.fixture
def two_sessions(data_dir: Path, tmp_path: Path) -> tuple[str, str]:
    """Two stored sessions of the synthetic biped, one recorded success trial each (bags on disk)."""
    config = st.write_config(tmp_path)
    loaded = load_robot_config(config)
    store = Store.open()
    robot = store.robot_for_config(loaded.config.name, config.read_text(), str(config), loaded.config.leg_length,
                                   loaded.config.mass)
    ids = []
    for k in range(2):
        session = store.create_session(robot.id, "ada", session_id=f"20270101-00000{k}-beef")
        bag = tmp_path / f"bag{k}"
        st.write_bag(bag, duration=10.0, custom={"ratio": "0.25", "outcome": "success"})
        trial = store.create_trial(session.id, level_index=1, ratio=0.25, step_length=0.25 * loaded.config.leg_length,
                                   step_count=12, step_time=1.0, attempt=1, trial_number=1)
        store.update_trial(trial.id, state="reset", outcome="success", bag_path=str(bag))
        ids.append(session.id)
    store.close()
    return ids[0], ids[1]


def export(session: str, out: Path, capsys, *extra: str) -> tuple[int, str]:
    code, _, err = run_cli(["export", session, "--out", str(out), "--workers", "1", *extra], capsys)
    return code, err


def test_export_refuses_a_folder_of_other_things(two_sessions, capsys, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("\\documentclass{article}\n")
    for extra in ((), ("--force",)):
        code, err = export(two_sessions[0], out, capsys, *extra)
        assert code == 2
        assert "is not empty and not an i3sa export" in one_line(err)
    assert sorted(p.name for p in out.iterdir()) == ["thesis.tex"]


@pytest.mark.slow
def test_export_of_another_session_is_replaced_only_with_force(two_sessions, capsys, tmp_path):
    first, second = two_sessions
    out = tmp_path / "dataset"
    assert export(first, out, capsys)[0] == 0
    stale = out / "cond_9_run_42_jointStates.csv"
    stale.write_text("a run of the first session\n")
    code, err = export(second, out, capsys)
    assert code == 2
    assert f"holds the export of session {first}, not of session {second}" in one_line(err) and "--force" in err
    assert yaml.safe_load((out / "index.yaml").read_text())["session"] == first and stale.exists()
    assert export(second, out, capsys, "--force")[0] == 0
    assert yaml.safe_load((out / "index.yaml").read_text())["session"] == second
    assert not stale.exists()
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())


@pytest.mark.slow
def test_an_earlier_export_of_the_same_session_is_replaced_without_stale_runs(two_sessions, capsys, tmp_path):
    out = tmp_path / "dataset"
    assert export(two_sessions[0], out, capsys)[0] == 0
    stale = out / "eb_hum_bench" / "cond_7_run_3"
    stale.mkdir()
    assert export(two_sessions[0], out, capsys)[0] == 0
    assert not stale.exists() and (out / "index.yaml").is_file()


def test_a_failed_export_leaves_the_earlier_one(two_sessions, capsys, tmp_path):
    first, second = two_sessions
    out = tmp_path / "dataset"
    assert export(first, out, capsys)[0] == 0
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    bag = Path(tmp_path / "bag1")
    os.rename(bag, tmp_path / "bag1.moved")  # the second session's recording is gone: its export fails
    code, err = export(second, out, capsys, "--force")
    assert code == 2 and "no trial could be exported" in err and "Traceback" not in err
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before
    assert yaml.safe_load((out / "index.yaml").read_text())["session"] == first


@pytest.mark.parametrize("argv", [["sessions"], ["db", "current"], ["db", "upgrade"]], ids=" ".join)
def test_a_version_table_of_two_revisions_is_one_line(seeded, capsys, argv):
    with sqlite3.connect(seeded / "i3sa.db") as conn:
        conn.execute("INSERT INTO alembic_version VALUES ('0001b')")
    code, _, err = run_cli(argv, capsys)
    assert code == 2
    assert "records several schema revisions" in one_line(err) and "0001b" in err


@pytest.mark.parametrize("argv", [["sessions"], ["db", "upgrade"], ["analyze", "--session", "latest"]], ids=" ".join)
def test_i3sa_tables_without_a_revision_are_one_line_and_left_alone(seeded, capsys, argv):
    db = seeded / "i3sa.db"
    with sqlite3.connect(db) as conn:
        conn.execute("DROP TABLE alembic_version")
    code, _, err = run_cli(argv, capsys)
    assert code == 2
    assert "has i3sa's tables" in one_line(err) and "no schema revision" in err
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT count(*) FROM trials").fetchone() == (2,)
