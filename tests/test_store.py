"""The database: migrations up and down, models agreeing with migrations, and immediate commits."""

from __future__ import annotations

import sqlite3

from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import create_engine, inspect, text

from db import migrate
from db.engine import make_engine
from db.models import Base
from db.store import Store
from tests.cli_run import i3sa

TABLES = {"robots", "sessions", "trials", "events", "analysis_runs", "analysis_results"}


def test_upgrade_to_head_and_back_to_base(db_url):
    engine = make_engine(db_url)
    assert migrate.current_revision(engine) is None
    migrate.upgrade(engine)
    assert migrate.current_revision(engine) == migrate.head_revision(engine)
    assert TABLES <= set(inspect(engine).get_table_names())
    migrate.downgrade(engine, "base")
    assert migrate.current_revision(engine) is None
    assert not TABLES & set(inspect(engine).get_table_names())
    engine.dispose()


def test_the_revisions_read_without_alembic_are_alembics(db_url, tmp_path):
    """current_revision and head_revision read the table and the scripts themselves; alembic agrees at every step."""
    from alembic.script import ScriptDirectory

    engine = make_engine(db_url)

    def alembics() -> str | None:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()

    assert migrate.head_revision() == ScriptDirectory.from_config(migrate.alembic_config()).get_heads()[0]
    assert migrate.current_revision(engine) is None is alembics()
    migrate.upgrade(engine)
    assert migrate.current_revision(engine) == alembics() == migrate.head_revision()
    migrate.downgrade(engine, "base")
    assert migrate.current_revision(engine) is None is alembics()
    engine.dispose()
    (tmp_path / "0001_a.py").write_text("revision = '0001'\ndown_revision = None\n")
    (tmp_path / "0002_b.py").write_text("revision: str = '0002'\ndown_revision: str | None = '0001'\n")
    assert migrate.script_revisions(tmp_path) == {"0001": (), "0002": ("0001",)}


def test_models_and_migrations_agree(db_url):
    engine = make_engine(db_url)
    migrate.upgrade(engine)
    with engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
    assert diff == []
    engine.dispose()


def make_trial(store: Store):
    robot = store.robot_for_config("r", "name: r\n", "/x/r.yaml", 0.86, 77.5)
    session = store.create_session(robot.id, "ada")
    trial = store.create_trial(session.id, level_index=0, ratio=0.2, step_length=0.172, step_count=24,
                               step_time=1.0, attempt=1, trial_number=1)
    return session, trial


def test_trial_state_changes_are_visible_to_a_second_connection_at_once(db_url):
    store = Store.open(db_url)
    session, trial = make_trial(store)
    other = create_engine(db_url)
    for state, outcome in [("recording", None), ("ended", None), ("outcome", "fall"), ("reset", "fall")]:
        store.update_trial(trial.id, state=state, outcome=outcome)
        with other.connect() as conn:
            row = conn.execute(text("select state, outcome from trials where id = :i"), {"i": trial.id}).one()
        assert tuple(row) == (state, outcome)
    store.add_event(session.id, "note", {"text": "tether slack"}, trial_id=trial.id)
    with other.connect() as conn:
        assert conn.execute(text("select count(*) from events")).scalar() == 1
    other.dispose()
    store.close()


def test_robot_rows_are_shared_per_config_text(db_url):
    store = Store.open(db_url)
    a = store.robot_for_config("r", "name: r\n", "/x/r.yaml", 0.86, 77.5)
    b = store.robot_for_config("r", "name: r\n", "/x/r.yaml", 0.86, 77.5)
    c = store.robot_for_config("r", "name: r\nmass: 1\n", "/x/r.yaml", 0.86, 1.0)
    assert a.id == b.id != c.id
    store.close()


def test_sqlite_pragmas(tmp_path):
    store = Store.open(f"sqlite:///{tmp_path / 'p.db'}")
    with store.engine.connect() as conn:
        assert conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert conn.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
        assert conn.exec_driver_sql("PRAGMA busy_timeout").scalar() >= 5000
    store.close()


def test_cli_db_upgrade_creates_wal_database(data_dir):
    result = i3sa("db", "upgrade")
    assert result.returncode == 0, result.stderr
    path = data_dir / "i3sa.db"
    assert path.is_file()
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    head = migrate.head_revision(make_engine(f"sqlite:///{path}"))
    assert conn.execute("select version_num from alembic_version").fetchone()[0] == head
    conn.close()
    current = i3sa("db", "current")
    assert current.returncode == 0 and "up to date" in current.stdout
