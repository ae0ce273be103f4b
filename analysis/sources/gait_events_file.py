"""Reader for an EUROBENCH `gaitEvents.yaml` (the four keys of `analysis.gait_events.KEYS`) into `GaitEvents`."""

from __future__ import annotations

from pathlib import Path

import yaml

from analysis.gait_events import KEYS, GaitEvents
from analysis.sources.errors import SourceError


def read_gait_events(path: str | Path) -> GaitEvents:
    """Read a `gaitEvents.yaml`; every one of the four keys must be a list of numbers."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise SourceError(path, f"cannot read gait events: {exc}") from exc
    if not isinstance(doc, dict):
        raise SourceError(path, "expected a mapping with keys " + ", ".join(KEYS))
    values = {}
    for key in KEYS:
        if key not in doc:
            raise SourceError(path, f"missing key '{key}'")
        items = doc[key] if doc[key] is not None else []
        if not isinstance(items, list) or not all(isinstance(x, (int, float)) for x in items):
            raise SourceError(path, f"key '{key}' must be a list of seconds, got {items!r}")
        values[key] = tuple(sorted(float(x) for x in items))
    return GaitEvents(**values)
