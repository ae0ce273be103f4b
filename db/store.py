"""The store: the one way the app reads and writes records. Each write is its own committed transaction.

Opening a store migrates the database to the newest schema first, so every part of the app sees the same
tables. Objects returned are detached snapshots (no lazy loading after the call returns). Reads run in deferred
transactions (no SQLite write lock); `Store.open(readonly=True)` serves the query commands, from a read-only
archive too. A database that cannot serve (damaged file, no server, bad URL, read-only for a write) raises a
`db.errors.DatabaseUnavailable` with a one-line message.
"""

from __future__ import annotations

import hashlib
import json
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path
from typing import Any, TypeVar

from sqlalchemy import Engine, select
from sqlalchemy.orm import Session as OrmSession
from sqlalchemy.orm import selectinload, sessionmaker

from db import migrate
from db.engine import READ_OPTION, make_engine, make_read_engine, require_writable
from db.errors import (
    DatabaseUnavailable,
    NoDatabase,
    ReadOnlyDatabase,
    database_faults,
    display_url,
    no_database_message,
    sqlite_path,
)
from db.models import AnalysisResult, AnalysisRun, Base, Event, Robot, Session, Trial, utcnow
from db.states import SESSION_STATES, TRIAL_STATES
from robot_config.paths import database_url

Row = TypeVar("Row", bound=Base)


def new_session_id(now: datetime | None = None) -> str:
    """A sortable, readable session id such as `20261213-204512-3fa9`."""
    now = now or utcnow()
    return f"{now:%Y%m%d-%H%M%S}-{secrets.token_hex(2)}"


def config_hash(text: str) -> str:
    """SHA-256 of a config file's text: two sessions share a robot row only when the config is identical."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@contextmanager
def _disposed_on_error(engine: Engine) -> Iterator[None]:
    """Close `engine`'s connections when opening the store fails (the caller gets an error, not a store)."""
    try:
        yield
    except BaseException:
        engine.dispose()
        raise


class Store:
    """Records of robots, sessions, trials, events and analyses in one database."""

    def __init__(self, engine: Engine, *, url: str = "", readonly: bool = False) -> None:
        self.engine = engine
        self.url = url or str(engine.url)
        self.readonly = readonly
        self._sessions = sessionmaker(engine, expire_on_commit=False)
        self._readers = sessionmaker(engine.execution_options(**{READ_OPTION: True}), expire_on_commit=False)

    @classmethod
    def open(cls, url: str | None = None, *, migrate_to_head: bool = True, readonly: bool = False) -> Store:
        """Open the database at `url` (default: `$I3SA_DATABASE_URL` or the data dir's SQLite) and migrate it if behind.

        `readonly=True` (the query commands) gives a store that only reads: a SQLite file that does not exist is
        refused (`NoDatabase`: a mistyped path is not an empty store), one that cannot be written is opened
        read-only, and only a database that is behind and writable is migrated. Raises `DatabaseUnavailable`
        when the database cannot serve (`UnusableSchema` at a revision a newer i3sa wrote).
        """
        url = url or database_url()
        if readonly:
            return cls._open_for_reading(url)
        require_writable(url)
        engine = make_engine(url)
        with database_faults(url, engine), _disposed_on_error(engine):
            current = migrate.check_schema(engine, display_url(url))
            if migrate_to_head and current != migrate.head_revision(engine):
                migrate.upgrade(engine)
        return cls(engine, url=url)

    @classmethod
    def _open_for_reading(cls, url: str) -> Store:
        path = sqlite_path(url)
        if path is not None and not Path(path).expanduser().exists():
            raise NoDatabase(no_database_message(path))
        engine, readonly = make_read_engine(url)
        with database_faults(url, engine), _disposed_on_error(engine):
            current, head = migrate.check_schema(engine, display_url(url)), migrate.head_revision(engine)
            if current != head:
                if readonly:
                    raise DatabaseUnavailable(
                        f"{display_url(url)} is at schema revision {current or 'none'}, this i3sa reads {head}, and "
                        "it is read-only: upgrade a writable copy with `i3sa db upgrade`")
                migrate.upgrade(engine)
        return cls(engine, url=url, readonly=True)

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def check_writable(self) -> None:
        """Take and release the write lock once: `DatabaseUnavailable` now rather than mid-session."""
        with self.unit() as orm:
            orm.connection()  # the ORM begins lazily: this is what takes the lock (BEGIN IMMEDIATE on SQLite)

    @contextmanager
    def unit(self) -> Iterator[OrmSession]:
        """One write transaction, committed on success and rolled back on error."""
        if self.readonly:
            raise ReadOnlyDatabase(f"{display_url(self.url)} was opened for reading only: this command cannot write")
        with database_faults(self.url), self._sessions.begin() as orm:
            yield orm

    @contextmanager
    def reading(self) -> Iterator[OrmSession]:
        """One read transaction: a consistent snapshot that never takes (or waits for) SQLite's write lock."""
        with database_faults(self.url), self._readers.begin() as orm:
            yield orm

    def _update(self, model: type[Row], key: object, changes: dict[str, Any]) -> Row:
        """Set `changes` on the row `key` of `model` and commit; KeyError when there is no such row."""
        with self.unit() as orm:
            row = orm.get(model, key)
            if row is None:
                raise KeyError(f"no {model.__tablename__[:-1]} {key}")
            for name, value in changes.items():
                setattr(row, name, value)
            return row

    # robots

    def robot_for_config(self, name: str, text: str, path: str, leg_length: float, mass: float) -> Robot:
        """The robot row for this exact config text, created on first use."""
        digest = config_hash(text)
        with self.unit() as orm:
            robot = orm.scalar(select(Robot).where(Robot.name == name, Robot.config_hash == digest))
            if robot is None:
                robot = Robot(
                    name=name, config_hash=digest, config_snapshot=text, config_path=path,
                    leg_length=leg_length, mass=mass,
                )
                orm.add(robot)
                orm.flush()
            return robot

    # sessions

    def create_session(
        self, robot_id: int, operator: str, *, controller_name: str = "", controller_version: str = "",
        notes: str = "", protocol: dict[str, Any] | None = None, session_id: str | None = None,
    ) -> Session:
        """A new active session."""
        with self.unit() as orm:
            session = Session(
                id=session_id or new_session_id(), robot_id=robot_id, operator=operator,
                controller_name=controller_name, controller_version=controller_version, notes=notes,
                protocol=json.dumps(protocol or {}), state="active",
            )
            orm.add(session)
            orm.flush()
            return session

    def get_session(self, session_id: str) -> Session | None:
        """A session with its robot and trials loaded, or None."""
        with self.reading() as orm:
            return orm.scalar(
                select(Session).where(Session.id == session_id).options(
                    selectinload(Session.robot), selectinload(Session.trials)
                )
            )

    def list_sessions(self, *, state: str | None = None, robot: str | None = None) -> list[Session]:
        """Sessions, newest first, with robots and trials loaded."""
        query = select(Session).options(selectinload(Session.robot), selectinload(Session.trials))
        if state:
            query = query.where(Session.state == state)
        if robot:
            query = query.join(Robot).where(Robot.name == robot)
        with self.reading() as orm:
            return list(orm.scalars(query.order_by(Session.started_at.desc(), Session.id.desc())))

    def update_session(self, session_id: str, **changes: Any) -> Session:
        """Change fields of a session and commit at once."""
        if "state" in changes and changes["state"] not in SESSION_STATES:
            raise ValueError(f"unknown session state {changes['state']!r}; expected one of {SESSION_STATES}")
        return self._update(Session, session_id, changes)

    # trials

    def create_trial(self, session_id: str, **fields: Any) -> Trial:
        """A new trial in state `ready`."""
        with self.unit() as orm:
            trial = Trial(session_id=session_id, state="ready", **fields)
            orm.add(trial)
            orm.flush()
            return trial

    def update_trial(self, trial_id: int, **changes: Any) -> Trial:
        """Change fields of a trial (its state, outcome, times, bag...) and commit at once."""
        if "state" in changes and changes["state"] not in TRIAL_STATES:
            raise ValueError(f"unknown trial state {changes['state']!r}; expected one of {TRIAL_STATES}")
        return self._update(Trial, trial_id, changes)

    def get_trial(self, trial_id: int) -> Trial | None:
        with self.reading() as orm:
            return orm.scalar(select(Trial).where(Trial.id == trial_id).options(selectinload(Trial.events)))

    def trials(self, session_id: str) -> list[Trial]:
        """A session's trials in the order they were created."""
        with self.reading() as orm:
            return list(orm.scalars(select(Trial).where(Trial.session_id == session_id).order_by(Trial.id)))

    def find_trial_by_bag(self, bag_path: str) -> Trial | None:
        with self.reading() as orm:
            return orm.scalar(select(Trial).where(Trial.bag_path == bag_path))

    # events

    def add_event(self, session_id: str, kind: str, payload: dict[str, Any] | None = None,
                  trial_id: int | None = None) -> Event:
        """Record an annotation and commit it."""
        with self.unit() as orm:
            event = Event(session_id=session_id, trial_id=trial_id, kind=kind, payload=json.dumps(payload or {}))
            orm.add(event)
            orm.flush()
            return event

    def events(self, session_id: str, trial_id: int | None = None) -> list[Event]:
        query = select(Event).where(Event.session_id == session_id)
        if trial_id is not None:
            query = query.where(Event.trial_id == trial_id)
        with self.reading() as orm:
            return list(orm.scalars(query.order_by(Event.id)))

    # analysis

    def create_analysis_run(self, session_id: str, version: str) -> AnalysisRun:
        with self.unit() as orm:
            run = AnalysisRun(session_id=session_id, version=version, status="running")
            orm.add(run)
            orm.flush()
            return run

    def add_results(self, run_id: int, results: list[dict[str, Any]]) -> None:
        """Store result rows (`scope`, `key`, optional `trial_id`, `ratio`, `value`, `data`) of one run."""
        with self.unit() as orm:
            for row in results:
                data = row.get("data", "")
                orm.add(AnalysisResult(
                    run_id=run_id, scope=row["scope"], key=row["key"], trial_id=row.get("trial_id"),
                    ratio=row.get("ratio"), value=row.get("value"),
                    data=data if isinstance(data, str) else json.dumps(data),
                ))

    def finish_analysis_run(self, run_id: int, status: str, message: str = "") -> AnalysisRun:
        with self.unit() as orm:
            run = orm.get(AnalysisRun, run_id)
            if run is None:
                raise KeyError(f"no analysis run {run_id}")
            run.status, run.message, run.finished_at = status, message, utcnow()
            return run

    def analysis_runs(self, session_id: str) -> list[AnalysisRun]:
        """A session's analysis runs with their results, oldest first."""
        with self.reading() as orm:
            return list(orm.scalars(
                select(AnalysisRun).where(AnalysisRun.session_id == session_id)
                .options(selectinload(AnalysisRun.results)).order_by(AnalysisRun.id)
            ))

