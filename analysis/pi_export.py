"""EUROBENCH output of an analysis: one PI YAML per indicator (eurobench.md §1.4), curves as `;` CSV.

Layout under the output directory:
- `trials/<name>/<key>.yaml` - `type: vector`, one value per gait cycle (`cycle_1`, ...), for every Table II key;
  `trials/<name>/gaitEvents.yaml` - the detected events; `trials/<name>/curves.csv` - the per-cycle curves.
- `levels/<level>/<key>.yaml` - `type: vector`, `[mean, sd]` over the level's cycles (the I3SA PI convention,
  SD with ddof 1); `levels/<level>/cycles.yaml` - `type: scalar`; `levels/<level>/curves.csv` - `s` and the
  pointwise mean / SD / 95 % band of every indicator; `levels/<level>/fall_curves.csv` for a fall trial.
Values are SI (m, m/s, 1/s) at 9 significant digits (`analysis.number_format`); NaN is written as YAML `.nan` /
an empty CSV field.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import yaml

from analysis.cycles import SAMPLES
from analysis.gait_events import write_gait_events
from analysis.names import CURVE_NAMES, TABLE2_KEYS
from analysis.number_format import cell, tidy


def _clean(value: float) -> float:
    return tidy(float(value))


def pi_vector(values: Sequence[float], labels: Sequence[str] | None = None) -> dict:
    """A `type: vector` PI document."""
    doc: dict = {"type": "vector"}
    if labels is not None:
        doc["label"] = list(labels)
    doc["value"] = [_clean(v) for v in values]
    return doc


def pi_scalar(value: float) -> dict:
    """A `type: scalar` PI document."""
    return {"type": "scalar", "value": _clean(value)}


def write_pi(path: Path, doc: dict) -> None:
    """Write one PI document as YAML (flow lists, as in the EUROBENCH examples)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(doc, default_flow_style=None, sort_keys=False))


def write_csv(path: Path, header: Sequence[str], columns: Sequence[np.ndarray]) -> None:
    """A `;`-separated CSV with a header row; NaN cells are left empty."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = np.column_stack(columns) if columns else np.zeros((0, 0))
    lines = [";".join(header)]
    for row in rows:
        lines.append(";".join(map(cell, row.tolist())))
    path.write_text("\n".join(lines) + "\n")


def trial_name(index: int, source: str) -> str:
    """A unique, file-safe directory name for a trial: its index and the last two path parts."""
    parts = [p for p in Path(source).parts[-2:] if p not in ("/", "")]
    return f"trial_{index:02d}_" + re.sub(r"[^A-Za-z0-9._-]+", "_", "_".join(parts)).strip("_")


def level_name(ratio: float | None) -> str:
    """`ratio_0.35`, or `ratio_unknown` for sources without one."""
    return "ratio_unknown" if ratio is None else f"ratio_{ratio:.2f}"


def _curve_columns(curves: dict[str, np.ndarray]) -> tuple[list[str], list[np.ndarray]]:
    header, cols = ["s"], [np.linspace(0.0, 1.0, SAMPLES)]
    for name in CURVE_NAMES:
        block = curves.get(name)
        if block is None:
            continue
        block = np.atleast_2d(block)
        for k, row in enumerate(block, start=1):
            header.append(f"{name}_cycle_{k}")
            cols.append(row)
    return header, cols


def export_trial(folder: Path, result) -> None:
    """PI files, gait events and curves of one `TrialResult`."""
    labels = [f"cycle_{k}" for k in range(1, result.cycles + 1)]
    for key in TABLE2_KEYS:
        write_pi(folder / f"{key}.yaml", pi_vector([row[key] for row in result.table2], labels))
    write_gait_events(result.gait_events, _mkdir(folder) / "gaitEvents.yaml")
    header, cols = _curve_columns(result.curves)
    write_csv(folder / "curves.csv", header, cols)


def export_level(folder: Path, level) -> None:
    """PI files and band curves of one `LevelResult`."""
    for key in TABLE2_KEYS:
        stats = level.table2[key]
        write_pi(folder / f"{key}.yaml", pi_vector([stats["mean"], stats["sd"]], ["mean", "sd"]))
    write_pi(folder / "cycles.yaml", pi_scalar(level.cycles))
    header, cols = ["s"], [np.linspace(0.0, 1.0, SAMPLES)]
    for name in CURVE_NAMES:
        b = level.bands[name]
        header += [f"{name}_mean", f"{name}_sd", f"{name}_low", f"{name}_high"]
        cols += [b.mean, b.sd, b.low, b.high]
    write_csv(folder / "curves.csv", header, cols)
    if level.fall is not None and level.fall.fall_curves:
        names = [n for n in CURVE_NAMES if n in level.fall.fall_curves]
        write_csv(folder / "fall_curves.csv", ["s", *names],
                  [np.linspace(0.0, 1.0, SAMPLES), *(level.fall.fall_curves[n] for n in names)])


def export(out: str | Path, trials: Sequence, levels: Sequence) -> Path:
    """Write the whole analysis under `out` (created); returns it."""
    out = Path(out)
    for i, result in enumerate(trials, start=1):
        export_trial(out / "trials" / trial_name(i, result.source), result)
    for level in levels:
        export_level(out / "levels" / level_name(level.ratio), level)
    return out


def _mkdir(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return folder
