"""The robot config shared by the conductor, the analysis and the simulator: its schema, loader and paths.

The names below load on first use (PEP 562), so `robot_config.paths` alone costs no YAML or pydantic import.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from robot_config.loader import ConfigError, LoadedConfig, find_config, list_configs, load_robot_config
    from robot_config.schema import RobotConfig

_HOMES = {"ConfigError": "loader", "LoadedConfig": "loader", "find_config": "loader", "list_configs": "loader",
          "load_robot_config": "loader", "RobotConfig": "schema"}

__all__ = ["ConfigError", "LoadedConfig", "RobotConfig", "find_config", "list_configs", "load_robot_config"]


def __getattr__(name: str) -> Any:
    """The public names of the loader and the schema, imported when first asked for."""
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f"robot_config.{_HOMES[name]}"), name)
