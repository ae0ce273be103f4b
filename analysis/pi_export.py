"""EUROBENCH output of an analysis: one PI YAML per indicator (eurobench.md §1.4), curves as `;` CSV.

Layout under the output directory:
- `trials/<name>/<key>.yaml` - `type: vector`, one value per gait cycle (`cycle_1`, ...), for every Table II key;
  a fall trial's vector ends with its last cycle up to tipping (`fall_up_to_tipping`);
  `trials/<name>/gaitEvents.yaml` - the detected events; `trials/<name>/curves.csv` - the per-cycle curves.
- `levels/<level>/<key>.yaml` - `type: vector`, `[mean, sd]` over the level's cycles of successful trials (the
  I3SA PI convention, SD with ddof 1; `[mean]` from a single cycle); `levels/<level>/cycles.yaml` - `type:
  scalar`; `levels/<level>/curves.csv` - `s` and the pointwise mean / SD / 95 % band of every indicator;
  `levels/<level>/fall_curves.csv` - the fall trial's curves on its own `s`, up to the tipping fraction.
No holes: a value that does not exist (a cycle's figure, a level without successful trials) is left out, and a
PI file with nothing to hold is not written. Values are SI (m, m/s, 1/s) at 9 significant digits
(`analysis.number_format`); empty CSV fields are NaN.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml
from numpy.typing import ArrayLike

from analysis.cycles import SAMPLES
from analysis.gait_events import write_gait_events
from analysis.names import CURVE_NAMES, TABLE2_KEYS
from analysis.number_format import cell, tidy
from analysis.ratios import ratio_text

if TYPE_CHECKING:
    from analysis.results import LevelResult, TrialResult

PiYaml = dict[str, object]
"""A PI document as the data of its YAML file: `type`, `value` and, for vectors, `label`."""


def _clean(value: float) -> float:
    tidied: float = tidy(float(value))
    return tidied


def pi_vector(values: Sequence[float], labels: Sequence[str] | None = None) -> PiYaml:
    """A `type: vector` PI document."""
    doc: PiYaml = {"type": "vector"}
    if labels is not None:
        doc["label"] = list(labels)
    doc["value"] = [_clean(v) for v in values]
    return doc


def finite_pi_vector(values: Sequence[float | None], labels: Sequence[str]) -> PiYaml | None:
    """A `type: vector` PI document of the finite values (and their labels) only; None when none is finite."""
    kept = [(label, float(v)) for label, v in zip(labels, values, strict=True) if v is not None and np.isfinite(float(v))]
    return pi_vector([v for _, v in kept], [label for label, _ in kept]) if kept else None


def level_pi(mean: float | None, sd: float | None) -> PiYaml | None:
    """A level's `[mean, sd]` PI document (`[mean]` when the SD is undefined); None without a mean."""
    if mean is None or not np.isfinite(mean):
        return None
    if sd is None or not np.isfinite(sd):
        return pi_vector([mean], ["mean"])
    return pi_vector([mean, sd], ["mean", "sd"])


def pi_scalar(value: float) -> PiYaml:
    """A `type: scalar` PI document."""
    return {"type": "scalar", "value": _clean(value)}


def write_pi(path: Path, doc: PiYaml) -> None:
    """Write one PI document as YAML (flow lists, as in the EUROBENCH examples)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(doc, default_flow_style=None, sort_keys=False))


def write_csv(path: Path, header: Sequence[str], columns: Sequence[ArrayLike]) -> None:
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
    """`ratio_0.35` (`ratio_0.205`: as many decimals as keep levels apart), or `ratio_unknown` for sources without
    one."""
    return "ratio_unknown" if ratio is None else f"ratio_{ratio_text(ratio)}"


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


FALL_LABEL = "fall_up_to_tipping"


def trial_pi_values(per_cycle: Sequence[float | None], fall: float | None = None) -> PiYaml | None:
    """A trial's per-cycle PI document, a fall trial's last cycle up to tipping appended; None if it holds nothing."""
    labels = [f"cycle_{k}" for k in range(1, len(per_cycle) + 1)]
    values = list(per_cycle)
    if fall is not None:
        labels.append(FALL_LABEL)
        values.append(fall)
    return finite_pi_vector(values, labels)


def _write_if(path: Path, doc: PiYaml | None) -> None:
    if doc is not None:
        write_pi(path, doc)


def export_trial(folder: Path, result: TrialResult) -> None:
    """PI files, gait events and curves of one `TrialResult`."""
    fall = result.fall_segment.table2 if result.fall_segment is not None else {}
    for key in TABLE2_KEYS:
        _write_if(folder / f"{key}.yaml", trial_pi_values([row[key] for row in result.table2], fall.get(key)))
    write_gait_events(result.gait_events, _mkdir(folder) / "gaitEvents.yaml")
    header, cols = _curve_columns(result.curves)
    write_csv(folder / "curves.csv", header, cols)


def export_level(folder: Path, level: LevelResult) -> None:
    """PI files and band curves of one `LevelResult` (pooled files only when it has successful cycles)."""
    if level.cycles:
        for key in TABLE2_KEYS:
            stats = level.table2[key]
            _write_if(folder / f"{key}.yaml", level_pi(stats["mean"], stats["sd"]))
        write_pi(folder / "cycles.yaml", pi_scalar(level.cycles))
        header, cols = ["s"], [np.linspace(0.0, 1.0, SAMPLES)]
        for name in CURVE_NAMES:
            b = level.bands[name]
            sd = np.full(SAMPLES, np.nan) if b.sd is None else b.sd  # a band read back from the store has none
            header += [f"{name}_mean", f"{name}_sd", f"{name}_low", f"{name}_high"]
            cols += [np.asarray(b.mean), sd, np.asarray(b.low), np.asarray(b.high)]
        write_csv(folder / "curves.csv", header, cols)
    fall = level.fall_cycle
    if fall is not None:
        names = [n for n in CURVE_NAMES if n in fall.curves]
        write_csv(folder / "fall_curves.csv", ["s", *names], [fall.s, *(fall.curves[n] for n in names)])


def export(out: str | Path, trials: Sequence[TrialResult], levels: Sequence[LevelResult]) -> Path:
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
