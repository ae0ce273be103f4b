"""Where things live: the data directory, the robot config directories, the database URL."""

from __future__ import annotations

import os
from pathlib import Path

REPO_CONFIGS = Path(__file__).resolve().parent.parent / "configs" / "robots"
DEFAULT_ROBOT = "sim-reemc"


def data_dir() -> Path:
    """`$I3SA_DATA_DIR`, else `~/.local/share/i3sa`; bags, the SQLite database and logs live here."""
    env = os.environ.get("I3SA_DATA_DIR")
    return Path(env).expanduser() if env else Path.home() / ".local" / "share" / "i3sa"


def config_dirs() -> list[Path]:
    """Robot config directories in search order: `$I3SA_CONFIG_DIR` (os.pathsep list), then the shipped ones."""
    extra = [Path(p).expanduser() for p in os.environ.get("I3SA_CONFIG_DIR", "").split(os.pathsep) if p]
    return extra + [REPO_CONFIGS]


def database_url() -> str:
    """`$I3SA_DATABASE_URL`, else the SQLite file in the data directory."""
    return os.environ.get("I3SA_DATABASE_URL") or f"sqlite:///{data_dir() / 'i3sa.db'}"
