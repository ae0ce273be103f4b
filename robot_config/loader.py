"""Load and validate a robot config, turning every mistake into one message: file, line, key path, expectation."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from robot_config.paths import config_dirs
from robot_config.schema import RobotConfig


@dataclass(frozen=True)
class ConfigProblem:
    """One thing wrong with a config file."""

    key: str
    line: int | None
    message: str


class ConfigError(Exception):
    """A robot config that cannot be used; `str()` is the message shown to the user."""

    def __init__(self, path: Path | str, problems: list[ConfigProblem]) -> None:
        self.path = Path(path)
        self.problems = problems
        super().__init__(self._render())

    def _render(self) -> str:
        lines = []
        for p in self.problems:
            where = f"{self.path}:{p.line}" if p.line else f"{self.path}"
            key = f" {p.key}:" if p.key else ""
            lines.append(f"{where}:{key} {p.message}")
        return "\n".join(lines)


@dataclass(frozen=True)
class LoadedConfig:
    """A validated config with where it came from and the exact text it was read from (for snapshots)."""

    path: Path
    text: str
    config: RobotConfig

    @property
    def model_path(self) -> Path:
        """The model file, resolved relative to the YAML."""
        return (self.path.parent / self.config.model.file).resolve()


def find_config(name_or_path: str | Path) -> Path:
    """A config file from a path, or from a robot name looked up in the config directories."""
    candidate = Path(name_or_path).expanduser()
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        if not candidate.is_file():
            raise ConfigError(candidate, [ConfigProblem("", None, "no such config file")])
        return candidate
    for directory in config_dirs():
        for suffix in (".yaml", ".yml"):
            path = directory / f"{name_or_path}{suffix}"
            if path.is_file():
                return path
    known = ", ".join(sorted(p.stem for p in list_configs())) or "none"
    raise ConfigError(Path(str(name_or_path)), [ConfigProblem("", None, f"no robot config of that name (known: {known})")])


def list_configs() -> list[Path]:
    """Every robot config file in the config directories; an earlier directory hides a later same-named file."""
    found: dict[str, Path] = {}
    for directory in config_dirs():
        if directory.is_dir():
            for path in sorted(directory.glob("*.y*ml")):
                found.setdefault(path.stem, path)
    return [found[k] for k in sorted(found)]


def load_robot_config(name_or_path: str | Path) -> LoadedConfig:
    """Read, parse and validate a config; raises ConfigError naming the file, key and expectation."""
    path = find_config(name_or_path)
    text = path.read_text(encoding="utf-8")
    return parse_robot_config(text, path)


def parse_robot_config(text: str, path: Path) -> LoadedConfig:
    """Validate config `text` that was read from `path` (used for relative model paths and messages)."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(path, [ConfigProblem("", line, f"YAML syntax error: {problem}")]) from None
    if not isinstance(data, dict):
        raise ConfigError(path, [ConfigProblem("", 1, "expected a mapping of keys at the top level")])
    lines = _line_index(root)
    try:
        config = RobotConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(path, [_problem(err, lines) for err in exc.errors()]) from None
    loaded = LoadedConfig(path=path, text=text, config=config)
    if not loaded.model_path.is_file():
        raise ConfigError(
            path,
            [ConfigProblem("model.file", lines.get(("model", "file")), f"expected an existing model file, {loaded.model_path} does not exist")],
        )
    return loaded


def _problem(err: dict[str, Any], lines: dict[tuple, int]) -> ConfigProblem:
    loc = tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith("function-")))
    loc = tuple(x for x in loc if x not in ("tuple[float, float]",))
    key = _dotted(loc)
    line = None
    for depth in range(len(loc), -1, -1):
        line = lines.get(tuple(str(x) for x in loc[:depth]))
        if line:
            break
    message = str(err["msg"]).removeprefix("Value error, ")
    if err["type"] == "missing":
        message = "missing required key"
    elif err["type"] == "extra_forbidden":
        message = "unknown key (not part of the robot config schema)"
    elif "input" in err and err["type"] not in ("value_error", "assertion_error"):
        message = f"{message}, got {err['input']!r}"
    return ConfigProblem(key, line, message)


def _dotted(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _line_index(node: yaml.Node | None, prefix: tuple = ()) -> dict[tuple, int]:
    """Map every key path (as strings) to its 1-based line in the YAML text."""
    index: dict[tuple, int] = {}
    if node is None:
        return index
    index.setdefault(prefix, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            path = prefix + (str(key_node.value),)
            index[path] = key_node.start_mark.line + 1
            for sub, line in _line_index(value_node, path).items():
                index.setdefault(sub, line)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            for sub, line in _line_index(item, prefix + (str(i),)).items():
                index.setdefault(sub, line)
    return index
