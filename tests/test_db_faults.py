"""Database faults are one line and exit status 2; a read-only archive serves queries; reads never take the write lock.

Real SQLite files and, where a server answers on 127.0.0.1:5432, real PostgreSQL. The read-only archive is made
truly read-only: as root (where chmod would not stop a write) the command runs in a private mount namespace with
the data directory bind-mounted read-only; as another user the directory is chmod'ed a-w.
"""

from __future__ import annotations

import os
import shutil
import sqlite3
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from db_urls import PG_ADMIN_URL, postgres_available
from session_rows import make_robot, make_session

from conductor.cli import main
from db.errors import CorruptDatabase, DatabaseUnavailable, ReadOnlyDatabase
from db.store import Store

QUERIES = (["sessions"], ["trials"], ["show", "latest"], ["rank"], ["db", "current"], ["sessions", "--json"])
WRITERS = (["db", "upgrade"], ["analyze", "--session", "latest"])


@pytest.fixture
def seeded(data_dir: Path) -> Path:
    """A data dir whose SQLite store holds one concluded session of four trials."""
    store = Store.open()
    make_session(store, make_robot(store, "sim-reemc", 0.86), ["success", "success", "success", "fall"])
    store.close()
    return data_dir


def run_cli(argv: list[str], capsys) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("argv", [*QUERIES, *WRITERS], ids=" ".join)
def test_corrupt_sqlite_file_is_one_line_saying_how_to_move_it_aside(seeded, capsys, argv):
    db = seeded / "i3sa.db"
    with db.open("r+b") as fh:
        fh.write(b"\xff" * 100)
    code, _, err = run_cli(argv, capsys)
    assert code == 2
    line = one_line(err)
    assert str(db) in line and "not a SQLite database" in line and f"mv {db} {db}.corrupt" in line


def test_corrupt_file_raises_the_corrupt_kind(seeded):
    (seeded / "i3sa.db").write_bytes(b"this is no database" * 100)
    with pytest.raises(CorruptDatabase):
        Store.open(readonly=True)


@pytest.mark.parametrize("argv", [*QUERIES, *WRITERS], ids=" ".join)
@pytest.mark.parametrize("url, expected", [
    ("garbage://x", "is not usable: Can't load plugin"),
    ("postgresql+psycopg://postgres@127.0.0.1:1/x", "cannot reach the database server at 127.0.0.1:1"),
], ids=["bad URL", "port without listener"])
def test_unusable_url_is_one_line(data_dir, monkeypatch, capsys, argv, url, expected):
    monkeypatch.setenv("I3SA_DATABASE_URL", url)
    code, _, err = run_cli(argv, capsys)
    assert code == 2
    assert expected in one_line(err)


def test_missing_postgresql_database_says_how_to_create_it(data_dir, monkeypatch, capsys):
    reason = postgres_available()
    if reason:
        pytest.skip(reason)
    name = "i3sa_no_such_database_for_tests"
    monkeypatch.setenv("I3SA_DATABASE_URL", PG_ADMIN_URL.rsplit("/", 1)[0] + f"/{name}")
    for argv in (["sessions"], ["db", "upgrade"]):
        code, _, err = run_cli(argv, capsys)
        assert code == 2
        assert f"database '{name}' does not exist" in one_line(err) and f"createdb {name}" in err


def test_headless_run_refuses_a_corrupt_database_before_touching_the_robot(seeded, capsys):
    (seeded / "i3sa.db").write_bytes(b"\xff" * 4096)
    code, _, err = run_cli(["run", "--headless", "--auto", "--operator", "x", "--no-analysis"], capsys)
    assert code == 2
    assert "not a SQLite database" in one_line(err)


def _read_only_command(data: Path, argv: list[str]) -> subprocess.CompletedProcess:
    """Run `i3sa argv` with `data` truly read-only (see the module docstring)."""
    env = {**os.environ, "I3SA_DATA_DIR": str(data)}
    env.pop("I3SA_DATABASE_URL", None)
    cli = [sys.executable, "-m", "conductor.cli", *argv]
    if os.geteuid() == 0:
        if not shutil.which("unshare") or subprocess.run(["unshare", "-m", "true"]).returncode != 0:
            pytest.skip("running as root without `unshare -m`: cannot make a read-only mount")
        script = 'mount --make-rprivate / && mount --bind "$0" "$0" && mount -o remount,ro,bind "$0" "$0" && exec "$@"'
        return subprocess.run(["unshare", "-m", "sh", "-c", script, str(data), *cli], env=env,
                              capture_output=True, text=True, timeout=300)
    modes = {p: p.stat().st_mode for p in [data, *data.iterdir()]}
    try:
        for p in modes:
            p.chmod(stat.S_IMODE(modes[p]) & ~0o222)
        return subprocess.run(cli, env=env, capture_output=True, text=True, timeout=300)
    finally:
        for p, mode in modes.items():
            p.chmod(stat.S_IMODE(mode))


@pytest.mark.slow
def test_read_only_archive_serves_every_query_and_writers_refuse(seeded):
    before = sorted(p.name for p in seeded.iterdir())
    for argv in QUERIES:
        result = _read_only_command(seeded, argv)
        assert result.returncode == 0, (argv, result.stderr)
        assert "Traceback" not in result.stderr
    listing = _read_only_command(seeded, ["sessions"]).stdout
    assert "sim-reemc" in listing and "concluded" in listing
    for argv in (*WRITERS, ["run", "--headless", "--auto", "--operator", "x", "--no-analysis"]):
        result = _read_only_command(seeded, argv)
        assert result.returncode == 2, (argv, result.stdout, result.stderr)
        assert "read-only" in one_line(result.stderr)
    assert sorted(p.name for p in seeded.iterdir()) == before  # no -wal, -shm or logs appeared


def test_read_only_store_refuses_writes_in_process(seeded):
    store = Store.open(readonly=True)
    try:
        assert [s.robot.name for s in store.list_sessions()] == ["sim-reemc"]
        with pytest.raises(ReadOnlyDatabase, match="opened for reading only"):
            store.add_event(store.list_sessions()[0].id, "note")
    finally:
        store.close()


def test_reads_neither_take_nor_wait_for_the_write_lock(seeded):
    """A writer holds SQLite's write lock; queries still answer (with BEGIN IMMEDIATE they waited 10 s and failed)."""
    writer = sqlite3.connect(seeded / "i3sa.db", isolation_level=None)
    writer.execute("BEGIN IMMEDIATE")
    writer.execute("UPDATE sessions SET notes = 'being written'")
    try:
        for readonly in (True, False):
            store = Store.open(readonly=readonly)
            try:
                sessions = store.list_sessions()
                assert [s.notes for s in sessions] == [""]  # the snapshot before the writer commits
                assert len(store.trials(sessions[0].id)) == 4
            finally:
                store.close()
    finally:
        writer.execute("ROLLBACK")
        writer.close()


def test_locked_database_is_one_line_for_a_writer(seeded, capsys, monkeypatch):
    monkeypatch.setattr("db.engine.SQLITE_PRAGMAS", ("journal_mode=WAL", "foreign_keys=ON", "busy_timeout=200"))
    writer = sqlite3.connect(seeded / "i3sa.db", isolation_level=None)
    writer.execute("BEGIN IMMEDIATE")
    writer.execute("UPDATE sessions SET notes = 'x'")
    try:
        store = Store.open()
        try:
            with pytest.raises(DatabaseUnavailable, match="locked by another process"):
                store.add_event(store.list_sessions()[0].id, "note")
        finally:
            store.close()
    finally:
        writer.execute("ROLLBACK")
        writer.close()


def test_read_only_directory_with_pending_wal_and_no_shm_says_to_copy_it(tmp_path, monkeypatch):
    """SQLite cannot read WAL content without the -shm in a read-only place: refused, not read half."""
    from db.engine import _read_only_uri

    db = tmp_path / "i3sa.db"
    db.write_bytes(b"")
    (tmp_path / "i3sa.db-wal").write_bytes(b"x" * 100)
    monkeypatch.setattr("db.engine.os.access", lambda path, mode: False)
    with pytest.raises(DatabaseUnavailable, match="copy the data directory"):
        _read_only_uri(db)
    (tmp_path / "i3sa.db-wal").unlink()
    assert _read_only_uri(db).endswith("?immutable=1")
    (tmp_path / "i3sa.db-shm").write_bytes(b"")
    assert _read_only_uri(db).endswith("?mode=ro")


def test_headless_run_refuses_a_database_another_process_keeps_locked(seeded, capsys, monkeypatch):
    monkeypatch.setattr("db.engine.SQLITE_PRAGMAS", ("journal_mode=WAL", "foreign_keys=ON", "busy_timeout=200"))
    writer = sqlite3.connect(seeded / "i3sa.db", isolation_level=None)
    writer.execute("BEGIN IMMEDIATE")
    writer.execute("UPDATE sessions SET notes = 'x'")
    try:
        code, _, err = run_cli(["run", "--headless", "--auto", "--operator", "x", "--no-analysis"], capsys)
    finally:
        writer.execute("ROLLBACK")
        writer.close()
    assert code == 2
    assert "locked by another process" in one_line(err)
