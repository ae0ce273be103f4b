"""What the operator UI remembers between sessions (the last operator's name), in a small JSON file in the
user's data directory (`robot_config.paths.data_dir()`: `$I3SA_DATA_DIR`, else XDG data home)."""

from __future__ import annotations

import json
from pathlib import Path

from robot_config.paths import data_dir

STATE_FILE = "tui-state.json"


def state_path() -> Path:
    """Where the UI state is kept."""
    return data_dir() / STATE_FILE


def load_state() -> dict:
    """The stored UI state, empty when there is none or it is unreadable."""
    try:
        state = json.loads(state_path().read_text())
    except (OSError, ValueError):
        return {}
    return state if isinstance(state, dict) else {}


def last_operator() -> str:
    """The operator of the last session started from this UI ('' when none)."""
    value = load_state().get("operator", "")
    return value if isinstance(value, str) else ""


def remember_operator(name: str) -> None:
    """Keep `name` as the last operator (written atomically; a read-only home only loses the memory)."""
    if not name:
        return
    path = state_path()
    state = {**load_state(), "operator": name}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(state, indent=1))
        tmp.replace(path)
    except OSError:
        pass
