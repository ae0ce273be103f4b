"""Load and validate a robot config, turning every mistake into one message: file, line, key path, expectation.

Before the schema sees the data, the file itself is checked: at most `MAX_BYTES`, UTF-8 text (a binary or
otherwise encoded file is refused with the line of the first bad byte), YAML without duplicate keys, with at
most `MAX_ALIASES` aliases, `MAX_NODES` values once aliases are expanded and `MAX_DEPTH` levels of nesting (so
that an alias bomb cannot hang the loader), numbers of at most `MAX_NUMBER_CHARS` characters. Numbers follow
YAML 1.2 (`1e-4` is a number, not a string); two keys of one mapping that are the same number (`0.2` and `0.20`)
are a duplicate.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError
from pydantic_core import ErrorDetails

from i3sa_errors import I3saError
from robot_config.paths import config_dirs
from robot_config.schema import RobotConfig

MAX_BYTES = 1 << 20
MAX_ALIASES = 16
MAX_NODES = 20_000
MAX_DEPTH = 32
MAX_NUMBER_CHARS = 64  # a longer number is no measurement (and Python refuses ints past 4300 digits)
NUMBER_TAGS = ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")
KeyPath = tuple[str, ...]
"""A key's place in the YAML tree (`("topics", "imu", "name")`, list items by their index as text)."""
BOMS = {b"\xff\xfe\x00\x00": "UTF-32", b"\x00\x00\xfe\xff": "UTF-32", b"\xff\xfe": "UTF-16", b"\xfe\xff": "UTF-16"}


@dataclass(frozen=True)
class ConfigProblem:
    """One thing wrong with a config file."""

    key: str
    line: int | None
    message: str


class ConfigError(I3saError):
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
    lines: dict[KeyPath, int] = field(default_factory=dict, compare=False, repr=False)  # key path -> line

    @property
    def model_path(self) -> Path:
        """The model file, resolved relative to the YAML."""
        return (self.path.parent / self.config.model.file).resolve()


def find_config(name_or_path: str | Path) -> Path:
    """A config file from a path, or from a robot name looked up in the config directories."""
    candidate = Path(name_or_path).expanduser()
    try:
        if candidate.suffix in (".yaml", ".yml") or candidate.exists():
            if not candidate.is_file():
                raise ConfigError(candidate, [ConfigProblem("", None, "no such config file")])
            return candidate
        for directory in config_dirs():
            for suffix in (".yaml", ".yml"):
                path = directory / f"{name_or_path}{suffix}"
                if path.is_file():
                    return path
    except (OSError, ValueError) as exc:  # a name too long for the file system, a NUL byte
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        shown = str(name_or_path) if len(str(name_or_path)) <= 200 else f"{str(name_or_path)[:200]}…"
        raise ConfigError(Path(shown), [ConfigProblem("", None, f"not a usable config path ({why})")]) from None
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
    return parse_robot_config(read_config_text(path), path)


def read_config_text(path: Path) -> str:
    """The text of a config file: refused unless it is at most `MAX_BYTES` of UTF-8 text."""
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ConfigError(path, [ConfigProblem("", None, f"expected a text file of at most {MAX_BYTES} bytes, "
                                                             f"got {size} bytes")])
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(path, [ConfigProblem("", None, f"cannot read the file ({exc.strerror})")]) from None
    return decode_config(raw, path)


def decode_config(raw: bytes, path: Path) -> str:
    """`raw` as UTF-8 text; a byte-order mark of another encoding, a NUL byte or invalid UTF-8 is refused."""
    for bom, name in BOMS.items():
        if raw.startswith(bom):
            raise ConfigError(path, [ConfigProblem("", 1, f"expected UTF-8 text, got {name} (save the file as UTF-8)")])
    nul = raw.find(b"\x00")
    if nul >= 0:
        line = raw.count(b"\n", 0, nul) + 1
        raise ConfigError(path, [ConfigProblem("", line, "expected a text file, got a binary file (NUL byte)")])
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ConfigError(path, [ConfigProblem("", line, f"expected UTF-8 text, got byte 0x{raw[exc.start]:02x} at "
                                                         f"column {column} (save the file as UTF-8)")]) from None


class _ConfigLoader(yaml.SafeLoader):
    """PyYAML's safe loader with YAML 1.2 floats (`1e-4`) and a limit on aliases."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self.aliases = 0

    def compose_node(self, parent: yaml.Node | None, index: int) -> yaml.Node | None:
        if self.check_event(yaml.AliasEvent):
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]  # unannotated in types-PyYAML
                raise yaml.composer.ComposerError(None, None, f"expected at most {MAX_ALIASES} aliases (*name)", mark)
        return super().compose_node(parent, index)

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        """A value PyYAML cannot build (`2001-13-45`, `!!float abc`) is a YAML error at its line, not a crash."""
        try:
            return super().construct_object(node, deep=deep)
        except (ValueError, TypeError, OverflowError) as exc:
            raise yaml.constructor.ConstructorError(None, None, f"cannot read the value {str(node.value)[:80]!r} "
                                                    f"({exc})", node.start_mark) from None


_ConfigLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def yaml_data(text: str, path: Path) -> Any:
    """The YAML document in `text` as Python data, within the loader's limits (no schema); raises ConfigError."""
    return _compose(text, path)[0]


def _compose(text: str, path: Path) -> tuple[Any, dict[KeyPath, int]]:
    """(data, key path -> line) of the YAML in `text`: duplicates, alias and size limits checked first."""
    deep = _too_deep_flow(text)
    if deep is not None:
        raise ConfigError(path, [ConfigProblem("", deep, f"expected at most {MAX_DEPTH} levels of nesting")])
    loader = _ConfigLoader(text)
    try:
        root = loader.get_single_node()
        lines, problems = _index(root, path)
        if problems:
            raise ConfigError(path, problems)
        return (loader.construct_document(root) if root is not None else None), lines
    except yaml.YAMLError as exc:
        raise ConfigError(path, [_yaml_problem(exc, text)]) from None
    except RecursionError:
        raise ConfigError(path, [ConfigProblem("", None, f"expected at most {MAX_DEPTH} levels of nesting")]) from None
    finally:
        loader.dispose()


def _too_deep_flow(text: str) -> int | None:
    """The line where `[`/`{` nesting first passes `MAX_DEPTH` (outside quotes and comments), or None.

    PyYAML's scanner is quadratic in flow nesting (5000 levels take many seconds), so this is checked first.
    """
    depth, line, quote = 0, 1, ""
    previous = "\n"
    for char in text:
        if char == "\n":
            line += 1
            if quote != '"':
                quote = ""
        elif quote == "#":
            pass
        elif quote:
            if char == quote:
                quote = ""
        elif char in "'\"":
            quote = char
        elif char == "#" and previous in " \t\n":
            quote = "#"
        elif char in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return line
        elif char in "]}":
            depth = max(depth - 1, 0)
        previous = char
    return None


def parse_robot_config(text: str, path: Path) -> LoadedConfig:
    """Validate config `text` that was read from `path` (used for relative model paths and messages)."""
    data, lines = _compose(text, path)
    if not isinstance(data, dict):
        raise ConfigError(path, [ConfigProblem("", 1, "expected a mapping of keys at the top level")])
    try:
        config = RobotConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(path, [_problem(err, lines) for err in exc.errors()]) from None
    loaded = LoadedConfig(path=path, text=text, config=config, lines=lines)
    where = ("model.file", lines.get(("model", "file")))
    try:
        model = loaded.model_path
    except (OSError, RuntimeError) as exc:  # a symlink loop (RuntimeError before Python 3.13), a name too long
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ConfigError(path, [ConfigProblem(*where, f"expected an existing model file, {config.model.file!r} "
                                                       f"cannot be resolved ({why})")]) from None
    if not model.is_file():
        what = "is not a regular file" if model.exists() else "does not exist"
        raise ConfigError(path, [ConfigProblem(*where, f"expected an existing model file, {model} {what}")])
    return loaded


def _yaml_problem(exc: yaml.YAMLError, text: str) -> ConfigProblem:
    """A YAML error as a problem at its line (reader errors carry a character position instead of a mark)."""
    mark = getattr(exc, "problem_mark", None)
    position = getattr(exc, "position", None)
    if mark is not None:
        line = mark.line + 1
    elif position is not None:
        line = text.count("\n", 0, position) + 1
    else:
        line = None
    problem = getattr(exc, "problem", None) or getattr(exc, "reason", None) or str(exc)
    kind = "value" if isinstance(exc, yaml.constructor.ConstructorError) else "syntax"
    return ConfigProblem("", line, f"YAML {kind} error: {problem}")


def _problem(err: ErrorDetails, lines: dict[KeyPath, int]) -> ConfigProblem:
    loc = tuple(x for x in err["loc"] if not (isinstance(x, str) and x.startswith("function-")))
    loc = tuple(x for x in loc if x not in ("tuple[float, float]", "[key]"))
    key = _dotted(loc)
    line = None
    for depth in range(len(loc), -1, -1):
        line = lines.get(tuple(str(x) for x in loc[:depth]))
        if line:
            break
    message = str(err["msg"]).removeprefix("Value error, ")
    if message.startswith("Input should be "):
        message = "expected " + message.removeprefix("Input should be ")
    if err["type"] == "missing":
        message = "missing required key"
    elif err["type"] == "extra_forbidden":
        message = "unknown key (not part of the robot config schema)"
    elif "input" in err and err["type"] not in ("value_error", "assertion_error"):
        message = f"{message}, got {err['input']!r}"
    return ConfigProblem(key, line, message)


def _dotted(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _index(root: yaml.Node | None, path: Path) -> tuple[dict[KeyPath, int], list[ConfigProblem]]:
    """(key path -> 1-based line, duplicate keys) of a YAML tree, within `MAX_NODES` values and `MAX_DEPTH` levels.

    Aliases are followed (a value reached twice is indexed under both paths), so the node budget also bounds
    what an alias bomb would expand to. Float keys are indexed under their Python spelling too (0.40 -> "0.4").
    """
    index: dict[KeyPath, int] = {}
    problems: list[ConfigProblem] = []
    stack: list[tuple[yaml.Node, KeyPath]] = [] if root is None else [(root, ())]
    visited = 0
    while stack:
        node, prefix = stack.pop()
        visited += 1
        line = node.start_mark.line + 1
        if visited > MAX_NODES:
            raise ConfigError(path, [ConfigProblem(".".join(prefix), line, f"expected at most {MAX_NODES} values "
                                                                          "(aliases expanded)")])
        if len(prefix) > MAX_DEPTH:
            raise ConfigError(path, [ConfigProblem("", line, f"expected at most {MAX_DEPTH} levels of nesting")])
        index.setdefault(prefix, line)
        if isinstance(node, yaml.ScalarNode) and node.tag in NUMBER_TAGS and len(node.value) > MAX_NUMBER_CHARS:
            raise ConfigError(path, [ConfigProblem(".".join(prefix), line, f"expected a number of at most "
                                                   f"{MAX_NUMBER_CHARS} characters, got one of {len(node.value)}")])
        if isinstance(node, yaml.MappingNode):
            seen: dict[object, tuple[str, int]] = {}
            for key_node, value_node in node.value:
                key = str(key_node.value)
                key_line = key_node.start_mark.line + 1
                same = _key_identity(key_node)
                if same in seen and key != "<<":
                    dotted = ".".join(prefix + (key,))
                    first, first_line = seen[same]
                    spelled = "" if first == key else f" as {first}"
                    problems.append(ConfigProblem(dotted, key_line, f"duplicate key (first given at line {first_line}"
                                                                    f"{spelled}); expected every key once"))
                seen.setdefault(same, (key, key_line))
                for spelling in _key_spellings(key_node):
                    index.setdefault(prefix + (spelling,), key_line)
                stack.append((value_node, prefix + (key,)))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, prefix + (str(i),)) for i, item in enumerate(node.value))
    return index, problems


def _key_identity(key_node: yaml.Node) -> object:
    """What a mapping key means: a number's value (`0.2`, `0.20` and `2e-1` are one key), else its text."""
    key = str(key_node.value)
    if key_node.tag in NUMBER_TAGS and len(key) <= MAX_NUMBER_CHARS:
        try:
            return float(yaml.constructor.SafeConstructor().construct_object(key_node))
        except (ValueError, OverflowError, yaml.YAMLError):
            pass
    return key


def _key_spellings(key_node: yaml.Node) -> list[str]:
    """The key as written and, for a number, as Python prints it (pydantic's error locations use that)."""
    key = str(key_node.value)
    try:
        number = float(key)
    except ValueError:
        return [key]
    return [key, str(number)]
