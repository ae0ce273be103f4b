"""Which keys differ between two versions of a robot config (a session's stored snapshot and the file today).

Pure: both texts are parsed with the config loader's limits (no schema), and compared value by value, so a
changed comment or key order is no change. A list (a sole polygon, step times' table rows) counts as one value.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robot_config.loader import ConfigError, yaml_data

WHOLE_FILE = "(whole file: the stored snapshot is not a readable config)"


def changed_keys(old_text: str, new_text: str) -> list[str]:
    """Dotted key paths whose values differ between `old_text` and `new_text`, sorted; [] when they agree."""
    if old_text == new_text:
        return []
    try:
        old = yaml_data(old_text, Path("<stored snapshot>"))
        new = yaml_data(new_text, Path("<config>"))
    except ConfigError:
        return [WHOLE_FILE]
    return sorted(_diff(old, new, ()))


def _diff(old: Any, new: Any, prefix: tuple[str, ...]) -> list[str]:
    if isinstance(old, dict) and isinstance(new, dict):
        out: list[str] = []
        for key in {*old, *new}:
            if key not in old or key not in new:
                out.append(".".join((*prefix, str(key))))
            else:
                out += _diff(old[key], new[key], (*prefix, str(key)))
        return out
    return [] if old == new else [".".join(prefix) or "(top level)"]
