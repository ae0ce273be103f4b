"""The paper's Fig. 4/5/7 style plots: per indicator, the normalised gait cycle of each step size with its 95 % band.

Double-support phases are shaded grey, the fall trial is drawn dashed up to its tipping point and marked with ×
and its value there. Units are the paper's (cm, cm/s, 1/s, °/s, %, m²/s²). Matplotlib's Agg canvas, no pyplot
state, so it runs headless and from threads.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from analysis.names import LABELS
from conductor.reports.tables import step_cm
from conductor.session_analysis import LevelAnalysis

S = np.linspace(0.0, 1.0, 101)


@dataclass(frozen=True)
class Indicator:
    """One figure: its file stem, title, the stored curve names it shows (one panel each), unit and SI scale."""

    stem: str
    title: str
    curves: tuple[str, ...]
    unit: str
    scale: float


INDICATORS = (
    Indicator("d_bp", f"{LABELS['d_bp']}: CoP to base-of-support edge", ("d_bp",), "cm", 100.0),
    Indicator("d_bf", f"{LABELS['d_bf']}: FPE to base-of-support edge", ("d_bf",), "cm", 100.0),
    Indicator("d_bc", f"{LABELS['d_bc']}: capture point to base-of-support edge", ("d_bc",), "cm", 100.0),
    Indicator("am_x", f"{LABELS['am_x']}: centroidal angular momentum / (m l²)", ("am_x",), "1/s", 1.0),
    Indicator("am_y", f"{LABELS['am_y']}: centroidal angular momentum / (m l²)", ("am_y",), "1/s", 1.0),
    Indicator("am_z", f"{LABELS['am_z']}: centroidal angular momentum / (m l²)", ("am_z",), "1/s", 1.0),
    Indicator("foot_omega", "stance-foot angular velocity", ("foot_omega_x", "foot_omega_y"), "°/s", 180.0 / math.pi),
    Indicator("projection_error", "FPE projection error", ("fpe_projection_error",), "%", 100.0),
    Indicator("orbital_energy", "LIPM orbital energy", ("orbital_energy_x", "orbital_energy_y"), "m²/s²", 1.0),
    Indicator("dd_bf", LABELS["dd_bf"], ("dd_bf",), "cm/s", 100.0),
)
PANEL_LABELS = {"foot_omega_x": "about x", "foot_omega_y": "about y", "orbital_energy_x": "sagittal (x)",
                "orbital_energy_y": "lateral (y)"}


def double_support_windows(levels: Sequence[LevelAnalysis]) -> tuple[tuple[float, float], ...]:
    """The double-support windows to shade: averaged over the levels that report the most common count."""
    sets = [lv.double_support for lv in levels if lv.double_support]
    if not sets:
        return ()
    count = max({len(s) for s in sets}, key=lambda c: sum(len(s) == c for s in sets))
    chosen = np.array([s for s in sets if len(s) == count], dtype=float)
    return tuple((float(a), float(b)) for a, b in chosen.mean(axis=0))


def _as_array(values, scale: float) -> np.ndarray:
    return np.asarray(values, dtype=float) * scale


def draw_indicator(fig: Figure, indicator: Indicator, levels: Sequence[LevelAnalysis]) -> bool:
    """Draw one indicator's panels into `fig`; False when no level has its curves."""
    if not any(name in lv.curves for lv in levels for name in indicator.curves):
        return False
    axes = fig.subplots(1, len(indicator.curves), squeeze=False)[0]
    windows = double_support_windows(levels)
    colours = [f"C{i % 10}" for i in range(len(levels))]
    legend: dict[str, object] = {}
    for ax, name in zip(axes, indicator.curves):
        for a, b in windows:
            legend["double support"] = ax.axvspan(a, b, color="0.85", zorder=0)
        for lv, colour in zip(levels, colours):
            size = f"{step_cm(lv.step_length)} cm ({lv.ratio * 100:.0f} %)"
            band = lv.curves.get(name)
            if band is not None:
                lo, hi = _as_array(band.lo, indicator.scale), _as_array(band.hi, indicator.scale)
                patch = ax.fill_between(S, lo, hi, color=colour, alpha=0.25, linewidth=0)
                for edge in (lo, hi):  # thin edges keep a narrow band visible
                    ax.plot(S, edge, color=colour, linewidth=0.5, alpha=0.7)
                (line,) = ax.plot(S, _as_array(band.mean, indicator.scale), color=colour, linewidth=1.6)
                legend[f"{size}: mean and 95 % band, {lv.cycles} cycles"] = (patch, line)
            fall = lv.fall
            if fall is not None and name in fall.indicators:
                y = _as_array(fall.indicators[name], indicator.scale)
                s = np.asarray(fall.s, dtype=float)
                (dashed,) = ax.plot(s, y, color=colour, linestyle="--", linewidth=1.4)
                legend[f"{size}: fall trial"] = dashed
                finite = np.flatnonzero(np.isfinite(y))
                if finite.size:
                    j = finite[-1]
                    (cross,) = ax.plot([s[j]], [y[j]], marker="x", markersize=11, markeredgewidth=2.5,
                                       color="black", linestyle="none", zorder=5)
                    legend[f"tipping point of the fall (s = {fall.tipping:.2f})"] = cross
                    ax.annotate(f"{y[j]:.2f} {indicator.unit}", (s[j], y[j]), xytext=(8, -14),
                                textcoords="offset points", fontsize=8, fontweight="bold")
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel("normalised gait cycle, TO_R(n) to TO_R(n+1) (-)")
        panel = PANEL_LABELS.get(name)
        ax.set_ylabel(f"{indicator.title.split(':')[0]}{' ' + panel if panel else ''} ({indicator.unit})")
        ax.grid(True, linewidth=0.3)
    fig.suptitle(indicator.title)
    rows = math.ceil(len(legend) / 2)
    fig.legend(list(legend.values()), list(legend.keys()), loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.subplots_adjust(bottom=0.14 + 0.035 * rows, top=0.90, wspace=0.3)
    return True


def write_indicator(indicator: Indicator, levels: Sequence[LevelAnalysis], out_dir: Path) -> list[Path]:
    """Write `<stem>.png` and `<stem>.pdf` for one indicator; [] when there is nothing to plot."""
    width = 6.4 * len(indicator.curves)
    fig = Figure(figsize=(width, 5.6), dpi=120)
    FigureCanvasAgg(fig)
    if not draw_indicator(fig, indicator, levels):
        return []
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / f"{indicator.stem}.png", out_dir / f"{indicator.stem}.pdf"]
    for path in paths:
        fig.savefig(path)
    return paths


def write_figures(levels: Sequence[LevelAnalysis], out_dir: Path,
                  progress: Callable[[int, int], None] | None = None) -> list[Path]:
    """Every indicator's figure (PNG + PDF) into `out_dir`; `progress(done, total)` after each indicator."""
    paths: list[Path] = []
    for done, indicator in enumerate(INDICATORS, start=1):
        paths += write_indicator(indicator, levels, out_dir)
        if progress:
            progress(done, len(INDICATORS))
    return paths
