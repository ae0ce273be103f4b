"""Where things live: the data directory, the robot config directories, the database URL.

Shipped robot configs and their models are package data of `configs` (found with `importlib.resources`, so they
are there in a wheel install as in the source tree); user configs and data follow the XDG base directories.
"""

from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path

DEFAULT_ROBOT = "sim-reemc"


def shipped_configs() -> Path:
    """The robot configs installed with i3sa (`configs/robots/`, package data of the `configs` package)."""
    return Path(str(files("configs") / "robots"))


SHIPPED_CONFIGS = shipped_configs()


def _xdg(variable: str, default: str) -> Path:
    """An XDG base directory: `$variable` when set to an absolute path (the spec ignores relative ones), else `~/default`."""
    value = os.environ.get(variable, "")
    return Path(value) if value and Path(value).is_absolute() else Path.home() / default


def data_dir() -> Path:
    """`$I3SA_DATA_DIR`, else `$XDG_DATA_HOME/i3sa`, else `~/.local/share/i3sa`: bags, the SQLite database, logs."""
    env = os.environ.get("I3SA_DATA_DIR")
    return Path(env).expanduser() if env else _xdg("XDG_DATA_HOME", ".local/share") / "i3sa"


def user_config_dir() -> Path:
    """The user's robot configs: `$XDG_CONFIG_HOME/i3sa/robots`, else `~/.config/i3sa/robots`."""
    return _xdg("XDG_CONFIG_HOME", ".config") / "i3sa" / "robots"


def config_dirs() -> list[Path]:
    """Robot config directories in search order: `$I3SA_CONFIG_DIR` (os.pathsep list), the user's, the shipped ones."""
    extra = [Path(p).expanduser() for p in os.environ.get("I3SA_CONFIG_DIR", "").split(os.pathsep) if p]
    return [*extra, user_config_dir(), SHIPPED_CONFIGS]


def database_url() -> str:
    """`$I3SA_DATABASE_URL`, else the SQLite file in the data directory."""
    return os.environ.get("I3SA_DATABASE_URL") or f"sqlite:///{data_dir() / 'i3sa.db'}"
