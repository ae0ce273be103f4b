"""What an i3sa EUROBENCH export says about one of its CSV trial folders: the run's outcome and level.

`i3sa export` writes `index.yaml` at the top of the dataset (`runs:` with `condition`, `run`, `trial_id`,
`ratio`, `outcome`) and `condition_Y.yaml` per level (`step_length`, ...); the analysable folders are
`eb_hum_bench/cond_Y_run_Z/`. A folder named `cond_Y_run_Z` (or holding `cond_Y_run_Z_*` files) is looked up in
the `index.yaml` of its parent or grandparent. A folder outside an i3sa export gets nothing; an index that
cannot be parsed is refused, naming it.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from analysis.sources.errors import SourceError

INDEX = "index.yaml"
_RUN = re.compile(r"cond_(\d+)_run_(\d+)")


def run_numbers(folder: Path) -> tuple[int, int] | None:
    """(condition, run) of a `cond_Y_run_Z` folder, or of its `cond_Y_run_Z_*` files; None otherwise."""
    match = _RUN.fullmatch(folder.name)
    if match:
        return int(match.group(1)), int(match.group(2))
    found = {(int(m.group(1)), int(m.group(2))) for p in folder.glob("cond_*_run_*_*") if (m := _RUN.match(p.name))}
    return found.pop() if len(found) == 1 else None


def _load(path: Path) -> dict[str, Any]:
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise SourceError(path, f"cannot read the export index: {exc}") from exc
    return doc if isinstance(doc, dict) else {}


def export_run_meta(folder: str | Path) -> dict[str, str]:
    """The folder's run in its export's index as metadata strings (`outcome`, `ratio`, `trial_id`, `tipping_time`,
    and `step_length`, `step_count` from its condition file)."""
    folder = Path(folder)
    numbers = run_numbers(folder)
    if numbers is None:
        return {}
    for root in (folder.parent, folder.parent.parent):
        index = root / INDEX
        if not index.is_file():
            continue
        doc = _load(index)
        runs = doc.get("runs")
        if not isinstance(runs, list):
            continue
        entry = next((r for r in runs if isinstance(r, dict)
                      and (r.get("condition"), r.get("run")) == numbers), None)
        if entry is None:
            return {}
        meta = {key: str(entry[key]) for key in ("outcome", "ratio", "trial_id", "tipping_time")
                if entry.get(key) is not None}
        meta["export_index"] = str(index)
        condition = root / f"condition_{numbers[0]}.yaml"
        if condition.is_file():
            level = _load(condition)
            meta.update({key: str(level[key]) for key in ("step_length", "step_count") if level.get(key) is not None})
        return meta
    return {}
