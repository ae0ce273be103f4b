"""Alembic, driven from code: upgrade/downgrade the store and tell its revision (no alembic.ini needed).

Alembic is imported only to migrate: the revisions that every store opening compares (the database's, the newest
script's) are read without it (a plain query of `alembic_version`, the scripts' `revision`/`down_revision`
assignments), which keeps alembic's import (~0.3 s of CPU) out of the read-only commands.

A database at a revision these migrations do not know (a newer i3sa wrote it), one that records several
revisions or has i3sa's tables but none, and an installation without its migrations are `UnusableSchema`
errors naming the revisions, never Alembic tracebacks.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import TYPE_CHECKING, Any

from db.engine import READ_OPTION
from db.errors import UnusableSchema

if TYPE_CHECKING:
    from alembic.config import Config
    from sqlalchemy import Engine

MIGRATIONS = Path(__file__).resolve().parent / "migrations"
VERSION_TABLE = "alembic_version"  # alembic's default, which db/migrations/env.py keeps


def alembic_config(engine: Engine | None = None) -> Config:
    """An Alembic config pointing at db/migrations that reuses `engine` (None: only to read the scripts)."""
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS))
    cfg.attributes["engine"] = engine
    return cfg


def script_revisions(folder: Path = MIGRATIONS / "versions") -> dict[str, tuple[str, ...]]:
    """Each migration script's revision and the revisions it follows, from its module-level assignments."""
    found: dict[str, tuple[str, ...]] = {}
    for path in sorted(folder.glob("*.py")):
        values: dict[str, Any] = {}
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            value: ast.expr | None
            if isinstance(node, ast.Assign) and len(node.targets) == 1:
                target, value = node.targets[0], node.value
            elif isinstance(node, (ast.AnnAssign, ast.AugAssign)):
                target, value = node.target, node.value
            else:
                continue
            if isinstance(target, ast.Name) and target.id in ("revision", "down_revision") and value is not None:
                values[target.id] = ast.literal_eval(value)
        if isinstance(values.get("revision"), str):
            down = values.get("down_revision")
            found[values["revision"]] = (down,) if isinstance(down, str) else tuple(down or ())
    return found


def known_revisions() -> dict[str, tuple[str, ...]]:
    """`script_revisions()` of the installed migrations; `UnusableSchema` when the installation lacks them."""
    revisions = script_revisions(MIGRATIONS / "versions") if (MIGRATIONS / "env.py").is_file() else {}
    if not revisions:
        raise UnusableSchema(f"the database migrations are missing ({MIGRATIONS} has no env.py or no scripts in "
                             "versions/): reinstall i3sa")
    return revisions


def head_revision(engine: Engine | None = None) -> str:
    """The newest migration's revision id: the one no script follows (`engine` is not used)."""
    revisions = known_revisions()
    followed = {parent for parents in revisions.values() for parent in parents}
    heads = [r for r in revisions if r not in followed]
    if len(heads) == 1:
        return heads[0]
    from alembic.script import ScriptDirectory  # several heads or none: alembic's own reading decides

    return ScriptDirectory.from_config(alembic_config(engine)).get_heads()[0]


def current_revision(engine: Engine, where: str | None = None) -> str | None:
    """The database's revision, or None for an empty database (read without taking SQLite's write lock).

    A version table of several revisions is `UnusableSchema` (no i3sa writes one: the file was edited or merged).
    """
    from sqlalchemy import inspect, text

    with engine.connect() as conn:
        conn.execution_options(**{READ_OPTION: True})
        if not inspect(conn).has_table(VERSION_TABLE):
            return None
        versions = conn.execute(text(f"SELECT version_num FROM {VERSION_TABLE}")).scalars().all()
    if len(versions) > 1:
        where = where or engine.url.render_as_string(hide_password=True)
        raise UnusableSchema(f"{where} records several schema revisions ({', '.join(versions)}); i3sa writes one: "
                             "restore a backup")
    return versions[0] if versions else None


def require_known(current: str | None, where: str) -> None:
    """Raise `UnusableSchema` when the database `where` is at a revision these migrations do not know."""
    if current is not None and current not in known_revisions():
        raise UnusableSchema(f"{where} is at schema revision {current}, which this i3sa does not know (its newest "
                             f"is {head_revision()}): a newer i3sa wrote it; use that version")


def check_schema(engine: Engine, where: str) -> str | None:
    """The database's revision, after refusing (`UnusableSchema`) one these migrations do not know, or i3sa's
    tables without any revision (its alembic_version table was lost: migrating would fail on them)."""
    current = current_revision(engine, where)
    require_known(current, where)
    if current is None:
        from sqlalchemy import inspect

        from db.models import Base

        with engine.connect() as conn:
            conn.execution_options(**{READ_OPTION: True})
            ours = sorted(set(inspect(conn).get_table_names()) & set(Base.metadata.tables))
        if ours:
            raise UnusableSchema(f"{where} has i3sa's tables ({', '.join(ours)}) but no schema revision (its "
                                 f"{VERSION_TABLE} table is missing): restore a backup")
    return current


def upgrade(engine: Engine, revision: str = "head") -> None:
    """Apply migrations up to `revision` (`UnusableSchema` for a revision the migrations do not know)."""
    from alembic import command
    from alembic.util.exc import CommandError

    known_revisions()
    try:
        command.upgrade(alembic_config(engine), revision)
    except CommandError as exc:
        raise UnusableSchema(f"cannot upgrade to revision {revision!r}: {exc}") from None


def downgrade(engine: Engine, revision: str = "base") -> None:
    """Revert migrations down to `revision`."""
    from alembic import command

    command.downgrade(alembic_config(engine), revision)
