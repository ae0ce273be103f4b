"""Table I (the protocol as run) and Table II (the stability figures as measured), as Markdown and CSV text.

Pure: built from `conductor.results.rows.LevelRow`s and `conductor.results.session_analysis.LevelAnalysis`es. Markdown uses
the paper's units (cm, cm/s, 1/s); CSV keeps SI units (m, m/s, 1/s), `,`-separated, one row per level. A level
with a fall has a second row, the fall trial's own entry: its figures up to the tipping point (the successful
trials' statistics stay as they are); the CSV's `entry` column says which row is which.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence

from analysis.names import TABLE2_KEYS, TABLE2_LABELS, in_paper_units, paper_unit
from analysis.ratios import percent_text
from conductor.results.reports.conventions import DISTANCE_NOTE, dd_bf_note
from conductor.results.reports.numbers import fixed, mean_sd, step_cm
from conductor.results.rows import LevelRow
from conductor.results.session_analysis import FallCurve, LevelAnalysis


def _cell(key: str, mean: float | None, sd: float | None) -> str:
    """`mean ± SD` of figure `key` in the paper's units and decimals (SD to two significant figures), `mean` alone
    without an SD, `-` without a mean."""
    if mean is None or not math.isfinite(mean):
        return "-"
    return mean_sd(in_paper_units(key, mean), in_paper_units(key, sd), paper_unit(key)[2])


def _si(value: float | None) -> str:
    return "" if value is None or not math.isfinite(value) else repr(float(value))


def table1_markdown(levels: Sequence[LevelRow], leg_length: float) -> str:
    """Table I as run: per level the step size (% leg, cm), steps, step time, distance covered and outcomes."""
    lines = [
        f"Table I (as run; leg length {leg_length:.4f} m)", "",
        "| % leg | step length (cm) | steps | step time (s) | covered (m) | successes | falls | other |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for lv in levels:
        lines.append(f"| {percent_text(lv.ratio)} | {step_cm(lv.step_length)} | {lv.step_count} | {lv.step_time:.2f} | "
                     f"{lv.step_count * lv.step_length:.2f} | {lv.successes} | {lv.falls} | {lv.uncounted} |")
    return "\n".join(lines) + "\n"


def table1_csv(levels: Sequence[LevelRow]) -> str:
    """Table I as CSV (SI units)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["ratio", "step_length_m", "step_count", "step_time_s", "covered_m", "successes", "falls", "other"])
    for lv in levels:
        writer.writerow([f"{lv.ratio:.4f}", f"{lv.step_length:.6f}", lv.step_count, f"{lv.step_time:.4f}",
                         f"{lv.step_count * lv.step_length:.4f}", lv.successes, lv.falls, lv.uncounted])
    return out.getvalue()


def _fall_label(fall: FallCurve) -> str:
    tip = fall.tipping_time
    return "fall" + (f", tipping at {fixed(tip, 2)} s" if tip is not None and math.isfinite(tip) else "")


def _fall_entry(lv: LevelAnalysis) -> FallCurve | None:
    """The level's fall trial when it has Table II figures of its own (up to tipping), else None."""
    fall = lv.fall
    return fall if fall is not None and any(v is not None and math.isfinite(v) for v in fall.table2.values()) else None


def _md_cells(figures: Mapping[str, tuple[float | None, float | None]]) -> list[str]:
    cells = []
    for key in TABLE2_KEYS:
        mean, sd = figures.get(key, (None, None))
        cells.append(_cell(key, mean, sd))
    return cells


def table2_markdown(levels: Sequence[LevelAnalysis], left_out: Sequence[str] = ()) -> str:
    """Table II as measured: mean ± SD over the gait cycles of each level's successful trials, paper units; a
    fall trial's figures up to tipping as its level's own row.

    Each column's unit is in its header; an SD keeps two significant figures (its mean the same decimals), and
    footnotes say what the distances' sign and d/dt d_BF mean, and which trials the analysis left out and why.
    """
    heads = [f"{TABLE2_LABELS[key]} ({paper_unit(key)[0]})" for key in TABLE2_KEYS]
    lines = ["Table II (as measured: mean ± SD over the gait cycles of the successful trials)", "",
             "| step length (cm) | cycles | " + " | ".join(heads) + " |", "|---|---|" + "---|" * len(heads)]
    for lv in levels:
        size = f"{step_cm(lv.step_length)} ({fixed(lv.ratio * 100, 0)} %)"
        lines.append(f"| {size} | {lv.cycles} | " + " | ".join(_md_cells(lv.table2)) + " |")
        entry = _fall_entry(lv)
        if entry is not None:
            fall: dict[str, tuple[float | None, float | None]] = {k: (v, None) for k, v in entry.table2.items()}
            lines.append(f"| {size} {_fall_label(entry)} | up to tipping | " + " | ".join(_md_cells(fall)) + " |")
    lines += ["", f"d_BP, d_BC, d_BF: {DISTANCE_NOTE}", "", dd_bf_note(), "",
              "AM: centroidal angular momentum divided by m l² (m: the robot's configured mass, l: its leg length)."]
    if left_out:
        lines += ["", "Left out (the analysis refused their recordings):", *(f"- {line}" for line in left_out)]
    return "\n".join(lines) + "\n"


def table2_csv(levels: Sequence[LevelAnalysis]) -> str:
    """Table II as CSV: per level ratio, step length, cycles and `<key>_mean`/`<key>_sd` in SI units; `entry` is
    `successful` for the pooled row and `fall` for the fall trial's row (its values up to tipping, no SD)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["ratio", "step_length_m", "cycles", *[f"{k}_{s}" for k in TABLE2_KEYS for s in ("mean", "sd")],
                     "entry", "tipping_time_s"])
    for lv in levels:
        row = [f"{lv.ratio:.4f}", f"{lv.step_length:.6f}", lv.cycles]
        for key in TABLE2_KEYS:
            mean, sd = lv.table2.get(key, (None, None))
            row += [_si(mean), _si(sd)]
        writer.writerow([*row, "successful", ""])
        entry = _fall_entry(lv)
        if entry is not None:
            fall_row: list[str | int] = [f"{lv.ratio:.4f}", f"{lv.step_length:.6f}", 0]
            for key in TABLE2_KEYS:
                fall_row += [_si(entry.table2.get(key)), ""]
            writer.writerow([*fall_row, "fall", _si(entry.tipping_time)])
    return out.getvalue()
