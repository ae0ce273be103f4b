"""The robot config shared by the conductor, the analysis and the simulator: its schema, loader and paths."""

from robot_config.loader import ConfigError, LoadedConfig, find_config, list_configs, load_robot_config
from robot_config.schema import RobotConfig

__all__ = ["ConfigError", "LoadedConfig", "RobotConfig", "find_config", "list_configs", "load_robot_config"]
