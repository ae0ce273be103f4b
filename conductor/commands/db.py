"""`i3sa db upgrade` migrates the database to the newest schema; `i3sa db current` prints its revision."""

from __future__ import annotations

import argparse

from db import migrate
from db.engine import make_engine
from robot_config.paths import database_url


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("db", help="database migrations (upgrade, current)",
                            description="Manage the i3sa database ($I3SA_DATABASE_URL, default "
                            "SQLite at $I3SA_DATA_DIR/i3sa.db).")
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    up = actions.add_parser("upgrade", help="apply all migrations (the app also does this at start-up)")
    up.add_argument("revision", nargs="?", default="head")
    up.set_defaults(func=run_upgrade)
    cur = actions.add_parser("current", help="print the database's revision and the newest one")
    cur.set_defaults(func=run_current)


def run_upgrade(args: argparse.Namespace) -> int:
    url = database_url()
    engine = make_engine(url)
    migrate.upgrade(engine, args.revision)
    print(f"{_safe(url)}: at revision {migrate.current_revision(engine)}")
    return 0


def run_current(_args: argparse.Namespace) -> int:
    url = database_url()
    engine = make_engine(url)
    current, head = migrate.current_revision(engine), migrate.head_revision(engine)
    state = "up to date" if current == head else f"behind (head is {head})"
    print(f"{_safe(url)}: revision {current or 'none (empty database)'}, {state}")
    return 0


def _safe(url: str) -> str:
    """The URL with any password hidden."""
    from sqlalchemy.engine import make_url

    return make_url(url).render_as_string(hide_password=True)
