"""`i3sa db upgrade` migrates the database to the newest schema; `i3sa db current` prints its revision."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from db.errors import NoDatabase, database_faults, no_database_message, sqlite_path
from robot_config.paths import database_url


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("db", help="database migrations (upgrade, current)",
                            description="Manage the i3sa database ($I3SA_DATABASE_URL, default "
                            "SQLite at $I3SA_DATA_DIR/i3sa.db).")
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    up = actions.add_parser("upgrade", help="apply all migrations, creating the database if there is none "
                            "(the app also does this at start-up)")
    up.add_argument("revision", nargs="?", default="head")
    up.set_defaults(func=run_upgrade)
    cur = actions.add_parser("current", help="print the database's revision and the newest one (read-only)",
                             description="Print the database's schema revision and the newest one. Read-only: "
                             "a database that does not exist is refused (exit status 2; with --json reported as "
                             "exists: false), not created.")
    cur.add_argument("--json", action="store_true", help="print JSON: url, exists, revision, head, up_to_date")
    cur.set_defaults(func=run_current)


def run_upgrade(args: argparse.Namespace) -> int:
    """Migrate to `args.revision`; a read-only or unreachable database is one line and exit status 2."""
    from db import migrate
    from db.engine import make_engine, require_writable

    url = database_url()
    require_writable(url)
    engine = make_engine(url)
    with database_faults(url, engine):
        migrate.check_schema(engine, _safe(url))
        migrate.upgrade(engine, args.revision)
        print(f"{_safe(url)}: at revision {migrate.current_revision(engine)}")
    return 0


def run_current(args: argparse.Namespace) -> int:
    """Print the revision without writing anything (a read-only archive works); a database that cannot be
    reached is one line and exit status 2 (`db.errors`)."""
    from db import migrate
    from db.engine import make_read_engine

    url = database_url()
    head = migrate.head_revision()
    path = sqlite_path(url)
    exists = path is None or Path(path).expanduser().is_file()
    current = None
    if exists:
        engine, _readonly = make_read_engine(url)
        try:
            with database_faults(url, engine):
                current = migrate.check_schema(engine, _safe(url))
        finally:
            engine.dispose()
    if args.json:
        print(json.dumps({"url": _safe(url), "exists": exists, "revision": current, "head": head,
                          "up_to_date": current == head}, indent=2))
        return 0
    if not exists:
        raise NoDatabase(f"{no_database_message(path)}; newest revision {head}")
    state = "up to date" if current == head else f"behind (head is {head})"
    print(f"{_safe(url)}: revision {current or 'none (empty database)'}, {state}")
    return 0


def _safe(url: str) -> str:
    """The URL with any password hidden."""
    from sqlalchemy.engine import make_url

    return make_url(url).render_as_string(hide_password=True)
