"""Engines for any SQLAlchemy URL; SQLite gets WAL, a busy timeout, foreign keys and BEGIN IMMEDIATE for writes.

Reads never take SQLite's write lock: a connection (or transaction) marked with the execution option
`i3sa_read=True`, and every connection of a read-only engine, begins with a deferred `BEGIN`, which in WAL mode
reads a snapshot without blocking the writer or being blocked by it. `make_read_engine` opens a SQLite file
read-only when its directory or the file cannot be written (an archive on a read-only mount): `mode=ro` where
SQLite can use the WAL index, `immutable=1` when the file has no pending WAL content (nothing can change it).
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Iterable
from pathlib import Path
from urllib.parse import quote

from sqlalchemy import Connection, Engine, create_engine, event
from sqlalchemy.engine import URL, make_url
from sqlalchemy.pool import ConnectionPoolEntry

from db.errors import DatabaseUnavailable, ReadOnlyDatabase, bad_url, read_only_message, sqlite_path

SQLITE_PRAGMAS = ("journal_mode=WAL", "synchronous=NORMAL", "foreign_keys=ON", "busy_timeout=10000")
READ_ONLY_PRAGMAS = ("query_only=ON", "foreign_keys=ON", "busy_timeout=10000")
PG_CONNECT_TIMEOUT_S = 10
READ_OPTION = "i3sa_read"


def make_engine(url: str) -> Engine:
    """An engine for `url`; for a SQLite file its directory is created and the pragmas set on every connection.

    Raises `BadDatabaseUrl` for a URL SQLAlchemy cannot use and `ReadOnlyDatabase` when the SQLite file's
    directory cannot be created.
    """
    try:
        parsed = make_url(url)
        if parsed.get_backend_name() != "sqlite":
            return create_engine(url, pool_pre_ping=True, connect_args=_server_connect_args(parsed))
        path = sqlite_path(url)
        if path is not None:
            _make_parent(Path(path).expanduser())
        engine = create_engine(url, connect_args={"check_same_thread": False})
    except DatabaseUnavailable:
        raise
    except Exception as exc:  # noqa: BLE001 - ArgumentError, NoSuchModuleError, a missing DBAPI module...
        raise bad_url(url, exc) from exc
    event.listen(engine, "connect", _sqlite_on_connect)
    event.listen(engine, "begin", _sqlite_on_begin)
    return engine


def make_read_engine(url: str) -> tuple[Engine, bool]:
    """(engine for reading `url`, whether it is read-only); a SQLite file that cannot be written is opened read-only.

    A missing SQLite file in a writable place gets the ordinary engine (it is created on first use, as before).
    """
    path = sqlite_path(url)
    if path is None:
        return make_engine(url), False
    file = Path(path).expanduser()
    why = not_writable(file)
    if why is None:
        return make_engine(url), False
    if not file.exists():
        raise DatabaseUnavailable(f"no database at {file} yet, and none can be created there ({why})")
    uri = _read_only_uri(file)
    engine = create_engine("sqlite://", creator=lambda: sqlite3.connect(uri, uri=True, check_same_thread=False))
    event.listen(engine, "connect", _read_only_on_connect)
    event.listen(engine, "begin", _deferred_begin)
    return engine, True


def not_writable(file: Path) -> str | None:
    """Why the SQLite `file` (and its directory, which holds the -wal/-shm files) cannot be written, or None."""
    directory = file.parent
    while not directory.exists() and directory != directory.parent:
        directory = directory.parent
    for target in ([file] if file.exists() else []) + [directory]:
        if not os.access(target, os.W_OK):
            return "read-only file system" if _read_only_mount(target) else f"no write permission on {target}"
    return None


def require_writable(url: str) -> None:
    """Raise `ReadOnlyDatabase` when `url` is a SQLite file that cannot be written (commands that record)."""
    path = sqlite_path(url)
    if path is None:
        return
    why = not_writable(Path(path).expanduser())
    if why is not None:
        raise ReadOnlyDatabase(read_only_message(path, why))


def _read_only_mount(path: Path) -> bool:
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def _read_only_uri(file: Path) -> str:
    """`mode=ro` when SQLite can use (or create) the WAL index, else `immutable=1` if no WAL content is pending."""
    base = f"file:{quote(str(file.resolve()))}"
    wal, shm = Path(f"{file}-wal"), Path(f"{file}-shm")
    if shm.exists() or os.access(file.parent, os.W_OK):
        return f"{base}?mode=ro"
    if wal.exists() and wal.stat().st_size > 0:
        raise DatabaseUnavailable(
            f"{file} has changes in {wal.name} that SQLite cannot read without {shm.name}, and its directory is "
            "read-only: copy the data directory to a writable place and run the command there")
    return f"{base}?immutable=1"


def _make_parent(file: Path) -> None:
    if file.parent.is_dir():
        return
    try:
        file.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReadOnlyDatabase(read_only_message(str(file), f"cannot create {file.parent}: {exc.strerror}")) from exc


def _server_connect_args(parsed: URL) -> dict[str, int]:
    """A connect timeout for PostgreSQL (an unreachable host must not hang a command for minutes)."""
    if parsed.get_backend_name() == "postgresql" and "connect_timeout" not in parsed.query:
        return {"connect_timeout": PG_CONNECT_TIMEOUT_S}
    return {}


def _set_pragmas(dbapi_conn: sqlite3.Connection, pragmas: Iterable[str]) -> None:
    dbapi_conn.isolation_level = None
    cursor = dbapi_conn.cursor()
    for pragma in pragmas:
        cursor.execute(f"PRAGMA {pragma}")
    cursor.close()


def _sqlite_on_connect(dbapi_conn: sqlite3.Connection, _record: ConnectionPoolEntry) -> None:
    _set_pragmas(dbapi_conn, SQLITE_PRAGMAS)


def _read_only_on_connect(dbapi_conn: sqlite3.Connection, _record: ConnectionPoolEntry) -> None:
    _set_pragmas(dbapi_conn, READ_ONLY_PRAGMAS)


def _sqlite_on_begin(conn: Connection) -> None:
    if conn.get_execution_options().get(READ_OPTION):
        conn.exec_driver_sql("BEGIN")
    else:
        conn.exec_driver_sql("BEGIN IMMEDIATE")


def _deferred_begin(conn: Connection) -> None:
    conn.exec_driver_sql("BEGIN")
