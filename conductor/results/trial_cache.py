"""Each trial analysed once: a trial's `TrialResult` kept on disk, keyed by everything that decides it.

The background analysis runs after every outcome of a session; without this it would analyse all the
session's recordings again each time, so its cost grew with the session. The key is the recording (path,
size and modification time of its files), the robot config's text, the trial's stored facts (level and
outcome), the analysis settings and `analysis.__version__`: a re-recorded bag, an edited config, a changed
outcome or a new analysis version is analysed anew; anything else is read back. Results live under
`<data dir>/cache/trials/` (safe to delete: they are made again). A cache that cannot be written (a read-only
archive) is simply not used.
"""

from __future__ import annotations

import hashlib
import pickle
from pathlib import Path

from analysis.pipeline import AnalysisSettings, TrialResult
from analysis.trial_facts import TrialFacts
from robot_config.paths import data_dir

CACHE_DIR = Path("cache") / "trials"


def _config_text(config_ref: str) -> str:
    path = Path(config_ref)
    try:
        return path.read_text() if path.is_file() else config_ref
    except OSError:
        return config_ref


def _recording_state(path: Path) -> list[tuple[str, int, int]]:
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    out = []
    for file in files:
        try:
            stat = file.stat()
        except OSError:
            continue
        out.append((str(file.relative_to(path) if path.is_dir() else file.name), stat.st_size, stat.st_mtime_ns))
    return out


def trial_key(bag: str | Path, config_ref: str, facts: TrialFacts, settings: AnalysisSettings) -> str:
    """The cache key of one trial's analysis (see the module docstring)."""
    import analysis

    path = Path(bag).expanduser().resolve()
    parts = (str(path), _recording_state(path), _config_text(config_ref), repr(facts), repr(settings),
             analysis.__version__)
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:32]


class TrialCache:
    """Stored `TrialResult`s under a directory (default `<data dir>/cache/trials`)."""

    def __init__(self, root: Path | None = None) -> None:
        self.root = Path(root) if root is not None else data_dir() / CACHE_DIR

    def get(self, key: str) -> TrialResult | None:
        """The result stored under `key`, None if there is none (or it cannot be read)."""
        try:
            with open(self.root / f"{key}.pickle", "rb") as fh:
                result = pickle.load(fh)
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
            return None
        return result if isinstance(result, TrialResult) else None

    def put(self, key: str, result: TrialResult) -> None:
        """Store `result` (atomically; silently skipped where the directory cannot be written)."""
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            tmp = self.root / f".{key}.tmp"
            with open(tmp, "wb") as fh:
                pickle.dump(result, fh, protocol=pickle.HIGHEST_PROTOCOL)
            tmp.replace(self.root / f"{key}.pickle")
        except OSError:
            return
