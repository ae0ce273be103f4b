"""What the analysis of one session yields, as the store keeps it: per-trial and per-level results -> result rows.

The analyzer (`conductor.results.analysis_service`) produces a `SessionAnalysis`; `result_rows()` turns it into the rows
of `Store.add_results` (keys in `conductor.results.result_keys`), and `stored_levels()` / `stored_trials()` read them back
for reports, ranking and the TUI (the one reader of stored rows: `level_results()` / `trial_results()` group them,
`stored_data()` / `stored_sd()` decode a row's JSON). Pure: no I/O.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, overload

from analysis.band import Band
from analysis.names import TABLE2_KEYS
from analysis.ratios import ratio_key
from conductor.results.result_keys import (
    CURVES_KEY,
    CYCLES_KEY,
    FALL_CURVES_KEY,
    RUN_OK,
    SCOPE_LEVEL,
    SCOPE_TRIAL,
    version_key,
)

if TYPE_CHECKING:
    from db.models import AnalysisResult, AnalysisRun

Curve = tuple[float, ...]


@dataclass(frozen=True)
class TrialAnalysis:
    """One trial's results: Table II statistics per gait cycle (SI units) and, for a fall, its tipping time (s).

    `detected_outcome` is the fall detector's view of the recording and `warnings` what the analysis noticed
    (a stated outcome the detector contradicts; a partial trial that could not be analysed), `notes` what does not
    touch the data (the conductor's lag). `refused` says why a successful or fall trial's recording could not be
    analysed: it is then left out of its level (no figures).
    """

    trial_id: int
    ratio: float
    outcome: str
    per_cycle: Mapping[str, Sequence[float]]
    tipping_time: float | None = None
    gait_events: Mapping[str, Sequence[float]] = field(default_factory=dict)
    detected_outcome: str = ""
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    refused: str = ""


@dataclass(frozen=True)
class FallCurve:
    """The fall trial's indicators over its last cycle up to the tipping point, on `s` (cycle fraction) from where
    the cycle starts to `tipping`, aligned to the level's gait phases (`analysis.cycles`); `table2` holds its
    Table II figures up to tipping (the fall's own entry), `tipping_time` the tipping time in the trial (s)."""

    trial_id: int
    tipping: float
    s: Curve
    indicators: Mapping[str, Curve]
    table2: Mapping[str, float | None] = field(default_factory=dict)
    tipping_time: float | None = None
    table2_window: str = ""
    aligned_to: str = ""


@dataclass(frozen=True)
class LevelAnalysis:
    """One level (step size): its Table II (mean, SD over the cycles of the successful trials) and its curves.

    `curves` maps an indicator name (see `conductor.results.reports.INDICATORS`) to its band; `double_support` lists the
    double-support windows of the normalised cycle as (start, end) fractions.
    """

    ratio: float
    step_length: float
    cycles: int
    table2: Mapping[str, tuple[float | None, float | None]]  # (mean, SD); None where the store has none
    curves: Mapping[str, Band] = field(default_factory=dict)
    double_support: tuple[tuple[float, float], ...] = ()
    fall: FallCurve | None = None


@dataclass(frozen=True)
class SessionAnalysis:
    """Everything the analysis of one session produced."""

    trials: tuple[TrialAnalysis, ...]
    levels: tuple[LevelAnalysis, ...]

    @property
    def refused(self) -> tuple[TrialAnalysis, ...]:
        """The trials whose recordings were refused (left out, with why)."""
        return tuple(t for t in self.trials if t.refused)


def latest_run(runs: Iterable[AnalysisRun]) -> AnalysisRun | None:
    """The successful run (`AnalysisRun`) with the newest analysis version (the later run wins a tie), or None."""
    ok = [r for r in runs if r.status == RUN_OK]
    return max(ok, key=lambda r: (version_key(r.version), r.id)) if ok else None


def _finite(values: Iterable[float]) -> list[float]:
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def mean_sd(values: Sequence[float]) -> tuple[float | None, float | None]:
    """Mean and SD (ddof = 1; None with fewer than two values) of the finite values."""
    vals = _finite(values)
    if not vals:
        return None, None
    mean = sum(vals) / len(vals)
    if len(vals) < 2:
        return mean, None
    return mean, math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))


def _num(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def result_rows(analysis: SessionAnalysis) -> list[dict[str, Any]]:
    """The store rows of a session analysis (scope trial: per-cycle stats; scope level: Table II and curves)."""
    rows: list[dict[str, Any]] = []
    for trial in analysis.trials:
        n = max((len(v) for v in trial.per_cycle.values()), default=0)
        rows.append({"scope": SCOPE_TRIAL, "trial_id": trial.trial_id, "ratio": trial.ratio, "key": CYCLES_KEY,
                     "value": float(n), "data": {"outcome": trial.outcome, "tipping_time": trial.tipping_time,
                                                 "gait_events": {k: list(v) for k, v in trial.gait_events.items()},
                                                 "detected_outcome": trial.detected_outcome,
                                                 "warnings": list(trial.warnings), "notes": list(trial.notes),
                                                 "refused": trial.refused}})
        for key in TABLE2_KEYS:
            values = list(trial.per_cycle.get(key, ()))
            mean, sd = mean_sd(values)
            rows.append({"scope": SCOPE_TRIAL, "trial_id": trial.trial_id, "ratio": trial.ratio, "key": key,
                         "value": mean, "data": {"sd": sd, "n": len(_finite(values)),
                                                 "per_cycle": [_num(v) for v in values]}})
    for level in analysis.levels:
        rows.append({"scope": SCOPE_LEVEL, "ratio": level.ratio, "key": CYCLES_KEY, "value": float(level.cycles),
                     "data": {"step_length": level.step_length}})
        for key in TABLE2_KEYS:
            if key not in level.table2:
                continue
            mean, sd = level.table2[key]
            rows.append({"scope": SCOPE_LEVEL, "ratio": level.ratio, "key": key, "value": _num(mean),
                         "data": {"sd": _num(sd), "n": level.cycles}})
        if level.curves:
            rows.append({"scope": SCOPE_LEVEL, "ratio": level.ratio, "key": CURVES_KEY, "data": {
                "double_support": [list(w) for w in level.double_support],
                "indicators": {name: {"mean": list(b.mean), "lo": list(b.low), "hi": list(b.high)}
                               for name, b in level.curves.items()},
            }})
        if level.fall is not None:
            f = level.fall
            rows.append({"scope": SCOPE_LEVEL, "ratio": level.ratio, "trial_id": f.trial_id, "key": FALL_CURVES_KEY,
                         "value": f.tipping, "data": {"s": list(f.s),
                                                      "indicators": {k: list(v) for k, v in f.indicators.items()},
                                                      "table2": dict(f.table2), "tipping_time": f.tipping_time,
                                                      "table2_window": f.table2_window,
                                                      "aligned_to": f.aligned_to}})
    return [_json_safe(r) for r in rows]


@overload
def _json_safe(value: dict[str, Any]) -> dict[str, Any]: ...
@overload
def _json_safe(value: object) -> object: ...
def _json_safe(value: object) -> object:
    """NaN/inf -> None everywhere, so the JSON is standard and PostgreSQL/SQLite store the same text."""
    if isinstance(value, float):
        return _num(value)
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _curve(values: Iterable[float | None]) -> Curve:
    return tuple(float("nan") if v is None else float(v) for v in values)


def stored_data(row: AnalysisResult) -> dict[str, Any]:
    """The JSON `data` of a stored result row (`AnalysisResult`), {} when it has none (or holds no object)."""
    data = json.loads(row.data or "{}")
    return data if isinstance(data, dict) else {}


def stored_sd(row: AnalysisResult) -> float | None:
    """The SD a figure's row keeps in its data (`{"sd", "n", "per_cycle"}`), None without a readable one."""
    try:
        sd = stored_data(row).get("sd")
    except (ValueError, AttributeError):
        return None
    return float(sd) if isinstance(sd, (int, float)) else None


def level_results(results: Iterable[AnalysisResult]) -> dict[float, dict[str, AnalysisResult]]:
    """One run's level rows by level in ascending ratio (each under the ratio first stored for it), then by key."""
    by_key: dict[float, tuple[float, dict[str, AnalysisResult]]] = {}
    for row in results:
        if row.scope == SCOPE_LEVEL and row.ratio is not None:
            by_key.setdefault(ratio_key(row.ratio), (row.ratio, {}))[1][row.key] = row
    return dict(sorted(by_key.values(), key=lambda item: item[0]))


def trial_results(results: Iterable[AnalysisResult]) -> dict[int, dict[str, AnalysisResult]]:
    """One run's trial rows by trial id in ascending order, then by key."""
    by_trial: dict[int, dict[str, AnalysisResult]] = {}
    for row in results:
        if row.scope == SCOPE_TRIAL and row.trial_id is not None:
            by_trial.setdefault(row.trial_id, {})[row.key] = row
    return dict(sorted(by_trial.items()))


def stored_levels(results: Iterable[AnalysisResult]) -> list[LevelAnalysis]:
    """The levels of one analysis run's result rows (`AnalysisResult`s), in ascending ratio."""
    levels = []
    for ratio, rows in level_results(results).items():
        cyc = rows.get(CYCLES_KEY)
        meta = stored_data(cyc) if cyc is not None else {}
        table2 = {key: (rows[key].value, stored_sd(rows[key])) for key in TABLE2_KEYS if key in rows}
        curves: dict[str, Band] = {}
        ds: tuple[tuple[float, float], ...] = ()
        fall: FallCurve | None = None
        if CURVES_KEY in rows:
            doc = stored_data(rows[CURVES_KEY])
            ds = tuple((float(a), float(b)) for a, b in doc.get("double_support", []))
            curves = {name: Band(_curve(b["mean"]), _curve(b["lo"]), _curve(b["hi"]))
                      for name, b in doc.get("indicators", {}).items()}
        row = rows.get(FALL_CURVES_KEY)
        if row is not None and row.trial_id is not None:  # written with its trial; a NaN tipping was stored as null
            doc = stored_data(row)
            fall = FallCurve(row.trial_id, float("nan") if row.value is None else row.value, _curve(doc["s"]),
                             {k: _curve(v) for k, v in doc.get("indicators", {}).items()},
                             dict(doc.get("table2", {})), doc.get("tipping_time"), doc.get("table2_window", ""),
                             doc.get("aligned_to", ""))
        levels.append(LevelAnalysis(
            ratio=ratio, step_length=float(meta.get("step_length", float("nan"))),
            cycles=int(cyc.value) if cyc is not None and cyc.value is not None else 0,
            table2=table2, curves=curves, double_support=ds, fall=fall,
        ))
    return levels


def stored_trials(results: Iterable[AnalysisResult]) -> list[TrialAnalysis]:
    """The trials of one analysis run's result rows, in trial id order."""
    out = []
    for trial_id, rows in trial_results(results).items():
        meta = stored_data(rows[CYCLES_KEY]) if CYCLES_KEY in rows else {}
        per_cycle = {k: tuple(float("nan") if v is None else v for v in stored_data(rows[k]).get("per_cycle", []))
                     for k in TABLE2_KEYS if k in rows}
        stored_ratio = next(iter(rows.values())).ratio
        ratio = float("nan") if stored_ratio is None else stored_ratio
        out.append(TrialAnalysis(trial_id, ratio, meta.get("outcome", ""), per_cycle, meta.get("tipping_time"),
                                 meta.get("gait_events", {}), meta.get("detected_outcome", ""),
                                 tuple(meta.get("warnings", ())), tuple(meta.get("notes", ())),
                                 meta.get("refused") or ""))
    return out
