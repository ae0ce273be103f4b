"""Alembic, driven from code: upgrade/downgrade the store and tell its revision (no alembic.ini needed)."""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Engine

from db.engine import READ_OPTION

MIGRATIONS = Path(__file__).resolve().parent / "migrations"


def alembic_config(engine: Engine | None = None) -> Config:
    """An Alembic config pointing at db/migrations that reuses `engine` (None: only to read the scripts)."""
    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS))
    cfg.attributes["engine"] = engine
    return cfg


def head_revision(engine: Engine | None = None) -> str:
    """The newest migration's revision id (read from the scripts; `engine` is not used)."""
    heads = ScriptDirectory.from_config(alembic_config(engine)).get_heads()
    return heads[0]


def current_revision(engine: Engine) -> str | None:
    """The database's revision, or None for an empty database (read without taking SQLite's write lock)."""
    with engine.connect() as conn:
        conn.execution_options(**{READ_OPTION: True})
        return MigrationContext.configure(conn).get_current_revision()


def upgrade(engine: Engine, revision: str = "head") -> None:
    """Apply migrations up to `revision`."""
    command.upgrade(alembic_config(engine), revision)


def downgrade(engine: Engine, revision: str = "base") -> None:
    """Revert migrations down to `revision`."""
    command.downgrade(alembic_config(engine), revision)
