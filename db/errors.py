"""Database faults as one-line messages: a damaged file, a server that does not answer, a bad URL, a read-only store.

Every command that touches the database lets these through to `conductor.cli`, which prints the message and
exits with status 2 (SQLAlchemy is imported only by the functions, so the CLI can catch these cheaply).
`database_fault(exc, url)` turns a SQLAlchemy/driver exception into one of them (or None when it is not a fault
of the database itself, e.g. an integrity error, which stays a bug to see).
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from i3sa_errors import I3saError

if TYPE_CHECKING:
    from sqlalchemy import Engine


class DatabaseUnavailable(I3saError):
    """The database cannot serve this command; `str()` is the one line shown to the user."""


class CorruptDatabase(DatabaseUnavailable):
    """The SQLite file is not a database, or its pages are damaged."""


class DatabaseUnreachable(DatabaseUnavailable):
    """The database server does not answer, refuses the login, or lacks the named database."""


class BadDatabaseUrl(DatabaseUnavailable):
    """`$I3SA_DATABASE_URL` is not a URL SQLAlchemy can use (unknown scheme, missing driver, malformed)."""


class ReadOnlyDatabase(DatabaseUnavailable):
    """The store is read-only (an archive on a read-only mount) and the command needs to write."""


class DatabaseBusy(DatabaseUnavailable):
    """Another process held the SQLite write lock for longer than the busy timeout."""


class NoDatabase(DatabaseUnavailable):
    """A query command was pointed at a SQLite file that does not exist (a mistyped path is not an empty store)."""


class UnusableSchema(DatabaseUnavailable):
    """The database's schema revision is unknown to this i3sa (a newer i3sa wrote it), or the migrations are missing."""


def display_url(url: str) -> str:
    """The URL with any password hidden (for messages)."""
    from sqlalchemy.engine import make_url

    try:
        return make_url(url).render_as_string(hide_password=True)
    except Exception:  # noqa: BLE001 - a URL that does not even parse is shown as given
        return url


def sqlite_path(url: str) -> str | None:
    """The file of a SQLite URL (None for other backends and for in-memory databases)."""
    from sqlalchemy import exc as sa_exc
    from sqlalchemy.engine import make_url

    try:
        parsed = make_url(url)
    except sa_exc.ArgumentError:
        return None
    if parsed.get_backend_name() != "sqlite" or not parsed.database or parsed.database == ":memory:":
        return None
    return parsed.database


def _first_line(exc: BaseException) -> str:
    text = str(getattr(exc, "orig", None) or exc).strip()
    return text.splitlines()[0].strip() if text else type(exc).__name__


def bad_url(url: str, exc: BaseException) -> BadDatabaseUrl:
    """The message for a URL that cannot give an engine (`create_engine` failed)."""
    where = f"database URL {display_url(url)!r} (I3SA_DATABASE_URL)"
    if isinstance(exc, ModuleNotFoundError):
        return BadDatabaseUrl(f"{where} needs the Python driver {exc.name!r}, which is not installed "
                              "(for PostgreSQL use postgresql+psycopg://user@host/db)")
    reason = _first_line(exc)
    return BadDatabaseUrl(f"{where} is not usable: {reason}; expected e.g. sqlite:////path/to/i3sa.db or "
                          "postgresql+psycopg://user@host/db")


def database_fault(exc: BaseException, url: str) -> DatabaseUnavailable | None:
    """A one-line `DatabaseUnavailable` for a driver error on `url`, or None when `exc` is not a database fault."""
    from sqlalchemy import exc as sa_exc

    if isinstance(exc, DatabaseUnavailable):
        return exc
    if isinstance(exc, (sa_exc.NoSuchModuleError, sa_exc.ArgumentError, ModuleNotFoundError)):
        return bad_url(url, exc)
    if isinstance(exc, sa_exc.IntegrityError) or not isinstance(exc, (sa_exc.OperationalError, sa_exc.DatabaseError)):
        return None
    reason = _first_line(exc)
    path = sqlite_path(url)
    if path is not None:
        return _sqlite_fault(path, reason)
    return _server_fault(url, reason)


def _sqlite_fault(path: str, reason: str) -> DatabaseUnavailable:
    low = reason.lower()
    if "not a database" in low or "malformed" in low or "corrupt" in low:
        return CorruptDatabase(
            f"{path} is damaged or not a SQLite database ({reason}); move it aside to start a new one "
            f"(mv {path} {path}.corrupt, and its -wal/-shm files if present) or restore a backup")
    if "readonly" in low or "read-only" in low:
        return ReadOnlyDatabase(read_only_message(path, reason))
    if "locked" in low or "busy" in low:
        return DatabaseBusy(f"{path} is locked by another process that is writing to it ({reason}); "
                            "try again when it has finished")
    if "unable to open" in low:
        return DatabaseUnavailable(f"cannot open {path} ({reason}): check that its directory exists and is readable")
    return DatabaseUnavailable(f"{path}: {reason}")


def no_database_message(path: str) -> str:
    """Why a query command refuses a SQLite file that is not there, and how to make one."""
    return (f"no database at {path}: nothing has been recorded there (check I3SA_DATA_DIR or I3SA_DATABASE_URL); "
            "`i3sa run` records into it, `i3sa db upgrade` creates an empty one")


def read_only_message(path: str, why: str) -> str:
    """Why a write to a read-only SQLite store is refused, and what still works."""
    return (f"{path} is read-only ({why}): this command writes to the database; "
            "the query commands (sessions, trials, show, rank, report, export, db current) still work")


def _server_fault(url: str, reason: str) -> DatabaseUnavailable:
    from sqlalchemy import exc as sa_exc
    from sqlalchemy.engine import make_url

    try:
        parsed = make_url(url)
        server = f"{parsed.host or 'localhost'}" + (f":{parsed.port}" if parsed.port else "")
        name = parsed.database or ""
    except sa_exc.ArgumentError:
        server, name = display_url(url), ""
    missing = re.search(r'database "([^"]+)" does not exist', reason)
    if missing:
        return DatabaseUnreachable(f"database {missing.group(1)!r} does not exist on the server at {server}: "
                                   f"create it (createdb {missing.group(1)}) or fix I3SA_DATABASE_URL")
    low = reason.lower()
    if "authentication" in low or "password" in low or "role" in low and "does not exist" in low:
        return DatabaseUnreachable(f"the database server at {server} refused the login ({reason})")
    if "refused" in low or "timeout" in low or "timed out" in low or "could not" in low or "resolve" in low:
        return DatabaseUnreachable(f"cannot reach the database server at {server} ({reason}): is it running, and "
                                   "is I3SA_DATABASE_URL right?")
    return DatabaseUnreachable(f"database {name or display_url(url)} at {server}: {reason}")


@contextmanager
def database_faults(url: str, engine: Engine | None = None) -> Iterator[None]:
    """Within this block, driver errors that mean "this database cannot serve" become `DatabaseUnavailable`."""
    from sqlalchemy import exc as sa_exc

    try:
        yield
    except (sa_exc.DBAPIError, sa_exc.NoSuchModuleError, sa_exc.ArgumentError) as exc:
        fault = database_fault(exc, url)
        if fault is None:
            raise
        if engine is not None:
            engine.dispose()
        raise fault from exc
