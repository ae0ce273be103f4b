"""The paper's Fig. 4/5/7 style plots: per indicator, the normalised gait cycle of each step size with its 95 % band.

Double-support phases are shaded grey and the gait events ticked along the top; the fall trial is drawn dashed
from s = 0 up to its own tipping fraction (`FallCurve.tipping`; values after it are not drawn) and marked × with
its value. The y limits are set by the successful trials' bands (plus a little room for the fall): a fall that
leaves them is clipped, with a ▼/▲ at the edge and its extreme value. Every label sits inside its axes, the
legend and a footnote below them (constrained layout), and no number prints as a negative zero. Units are the
paper's (cm, cm/s, 1/s, °/s, %, m²/s²). Matplotlib's Agg canvas, no pyplot state: headless and thread-safe.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backend_bases import RendererBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import ConstrainedLayoutEngine
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text

from analysis.names import LABELS, PAPER_UNITS
from analysis.ratios import percent_text
from conductor.results.reports import conventions
from conductor.results.reports.numbers import on_scale, step_cm
from conductor.results.session_analysis import FallCurve, LevelAnalysis

LegendHandle = Artist | tuple[Artist, ...]
"""What a legend entry shows: one artist, or a band and its mean line drawn over each other."""

S = np.linspace(0.0, 1.0, 101)
PAD = 0.06  # margin above and below the data, as a share of the shown range
FALL_ROOM = 0.35  # how far (share of the bands' range) the fall may widen the limits before it is clipped
PHASE_MIN_GAP = 0.08  # two gait events closer than this (cycle fraction) share one tick label
PANEL_SIZE = (6.4, 5.4)  # inches per panel
NOTE_SIZE = 7.0  # points, legend and footnote
MARGIN = 5.0  # points kept free around the legend and the footnote
LABEL_OFFSET = 7.0  # points between a marked point and its label


@dataclass(frozen=True)
class Indicator:
    """One figure: its file stem, title, the stored curve names it shows (one panel each), unit, SI scale, footnote."""

    stem: str
    title: str
    curves: tuple[str, ...]
    unit: str
    scale: float
    note: str = ""


def _paper(si_unit: str) -> tuple[str, float]:
    """The unit and SI scale Table II prints quantities of `si_unit` in (`analysis.names.PAPER_UNITS`)."""
    unit, scale, _digits = PAPER_UNITS[si_unit]
    return unit, scale


INDICATORS = (
    Indicator("d_bp", f"{LABELS['d_bp']}: CoP to base-of-support edge", ("d_bp",), *_paper("m"),
              conventions.DISTANCE_NOTE),
    Indicator("d_bf", f"{LABELS['d_bf']}: FPE to base-of-support edge", ("d_bf",), *_paper("m"),
              conventions.DISTANCE_NOTE),
    Indicator("d_bc", f"{LABELS['d_bc']}: capture point to base-of-support edge", ("d_bc",), *_paper("m"),
              conventions.DISTANCE_NOTE),
    Indicator("am_x", f"{LABELS['am_x']}: centroidal angular momentum / (m l²)", ("am_x",), *_paper("1/s")),
    Indicator("am_y", f"{LABELS['am_y']}: centroidal angular momentum / (m l²)", ("am_y",), *_paper("1/s")),
    Indicator("am_z", f"{LABELS['am_z']}: centroidal angular momentum / (m l²)", ("am_z",), *_paper("1/s")),
    Indicator("foot_omega", "stance-foot angular velocity", ("foot_omega_x", "foot_omega_y"), "°/s", 180.0 / math.pi,
              conventions.FOOT_OMEGA_NOTE),
    Indicator("projection_error", "FPE projection error", ("fpe_projection_error",), "%", 100.0,
              conventions.PROJECTION_ERROR_NOTE),
    Indicator("orbital_energy", "LIPM orbital energy", ("orbital_energy_x", "orbital_energy_y"), "m²/s²", 1.0,
              conventions.ORBITAL_ENERGY_NOTE),
    Indicator("dd_bf", LABELS["dd_bf"], ("dd_bf",), *_paper("m/s"), conventions.dd_bf_note()),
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


def phase_ticks(windows: Sequence[tuple[float, float]]) -> list[tuple[float, str]]:
    """Gait-event ticks (position, label) of the cycle TO_R, TD_R, TO_L, TD_L, TO_R from its two DS windows.

    Events closer than `PHASE_MIN_GAP` share one tick at their midpoint (`TD_R/TO_L`); other window counts: none.
    """
    if len(windows) != 2:
        return []
    (td_r, to_l), (td_l, end) = windows
    events = [(0.0, "TO_R"), (td_r, "TD_R"), (to_l, "TO_L"), (td_l, "TD_L"), (end, "TO_R")]
    ticks: list[tuple[float, str]] = []
    for pos, name in events:
        if ticks and pos - ticks[-1][0] < PHASE_MIN_GAP:
            prev_pos, prev_name = ticks.pop()
            ticks.append(((prev_pos + pos) / 2, f"{prev_name}/{name}"))
        else:
            ticks.append((pos, name))
    return ticks


def fall_values(fall: FallCurve, name: str, scale: float) -> tuple[np.ndarray, np.ndarray, int | None]:
    """(s, values in display units with NaN after the tipping fraction, index of the tipping sample or None)."""
    s = np.asarray(fall.s, dtype=float)
    y = np.asarray(fall.indicators[name], dtype=float) * scale
    tip = fall.tipping
    if tip is not None and math.isfinite(tip):
        y = np.where(s <= tip + 1e-9, y, np.nan)
    finite = np.flatnonzero(np.isfinite(y))
    return s, y, (int(finite[-1]) if finite.size else None)


def tipping_fraction(fall: FallCurve, s: np.ndarray, tip_index: int | None) -> float:
    """The fall's stored tipping fraction, or the s of its last finite sample when none was stored."""
    if fall.tipping is not None and math.isfinite(fall.tipping):
        return float(fall.tipping)
    return float(s[tip_index]) if tip_index is not None else math.nan


def _range(values: Sequence[np.ndarray]) -> tuple[float, float] | None:
    finite = [v[np.isfinite(v)] for v in values]
    finite = [v for v in finite if v.size]
    if not finite:
        return None
    return float(min(v.min() for v in finite)), float(max(v.max() for v in finite))


def view_limits(bands: Sequence[np.ndarray], falls: Sequence[np.ndarray]) -> tuple[float, float] | None:
    """y limits: the bands' range, widened toward the falls by at most `FALL_ROOM` of it, plus `PAD` each side."""
    band = _range(bands)
    fall = _range(falls)
    either = band if band is not None else fall
    if either is None:
        return None
    lo, hi = either
    if band is not None and fall is not None:
        room = FALL_ROOM * max(hi - lo, 1e-12)
        lo, hi = max(min(lo, fall[0]), lo - room), min(max(hi, fall[1]), hi + room)
    span = hi - lo if hi > lo else max(abs(hi), 1e-9)
    return lo - PAD * span, hi + PAD * span


def _label_inside(ax: Axes, x: float, y_frac: float, text: str, colour: str = "black") -> None:
    """Annotate (x data, y axes fraction) with `text`, offset toward the axes' centre so it stays inside them."""
    x0, x1 = ax.get_xlim()
    right = (x - x0) / (x1 - x0) > 0.5
    top = y_frac > 0.5
    ax.annotate(text, (x, y_frac), xycoords=ax.get_xaxis_transform(), annotation_clip=False,
                xytext=(-LABEL_OFFSET if right else LABEL_OFFSET, -LABEL_OFFSET if top else LABEL_OFFSET),
                textcoords="offset points", ha="right" if right else "left", va="top" if top else "bottom",
                fontsize=8, fontweight="bold", color=colour, zorder=6,
                bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.75})


def _fraction(value: float, limits: tuple[float, float]) -> float:
    return (value - limits[0]) / (limits[1] - limits[0])


def draw_fall(ax: Axes, fall: FallCurve, name: str, indicator: Indicator, colour: str,
              limits: tuple[float, float]) -> tuple[Line2D, float] | None:
    """The fall's dashed curve, its × and value, ▼/▲ with the extreme where it leaves `limits`.

    Returns (legend handle, tipping fraction), or None when the fall has no finite value of this curve.
    """
    s, y, j = fall_values(fall, name, indicator.scale)
    if j is None:
        return None
    ax.plot(s, y, color=colour, linestyle="--", linewidth=1.6, zorder=4,
            path_effects=[patheffects.withStroke(linewidth=3.2, foreground="white")])
    y_tip = float(np.clip(y[j], *limits))
    ax.plot([s[j]], [y_tip], marker="x", markersize=11, markeredgewidth=2.5, color="black", linestyle="none",
            zorder=5, clip_on=False)
    tip_frac = _fraction(y_tip, limits)
    span = limits[1] - limits[0]
    for side, beyond in (("low", y < limits[0]), ("high", y > limits[1])):
        if not beyond.any():
            continue
        k = int(np.nanargmin(y) if side == "low" else np.nanargmax(y))
        edge = 0.0 if side == "low" else 1.0
        ax.plot([s[k]], [edge], transform=ax.get_xaxis_transform(), marker="v" if side == "low" else "^",
                markersize=8, color=colour, markeredgecolor="black", linestyle="none", clip_on=False, zorder=6)
        if k != j:
            _label_inside(ax, float(s[k]), edge, f"{on_scale(y[k], span)} {indicator.unit}", colour)
    _label_inside(ax, float(s[j]), tip_frac, f"{on_scale(y[j], span)} {indicator.unit}")
    handle = Line2D([], [], color=colour, linestyle="--", linewidth=1.4, marker="x", markersize=8,
                    markeredgewidth=2.0, markeredgecolor="black")
    return handle, tipping_fraction(fall, s, j)


def _panel(ax: Axes, indicator: Indicator, name: str, levels: Sequence[LevelAnalysis],
           windows: Sequence[tuple[float, float]], legend: dict[str, LegendHandle]) -> None:
    """One panel: shading, bands and means, falls, limits, labels and the gait-event ticks along the top."""
    colours = [f"C{i % 10}" for i in range(len(levels))]
    for a, b in windows:
        ax.axvspan(a, b, color="0.85", zorder=0, linewidth=0)
    bands = []
    for lv, colour in zip(levels, colours, strict=True):
        band = lv.curves.get(name)
        if band is None:
            continue
        lo, mean, hi = (np.asarray(v, dtype=float) * indicator.scale for v in (band.low, band.mean, band.high))
        bands += [lo, hi]
        patch = ax.fill_between(S, lo, hi, color=colour, alpha=0.25, linewidth=0)
        for edge in (lo, hi):  # thin edges keep a narrow band visible
            ax.plot(S, edge, color=colour, linewidth=0.5, alpha=0.7)
        (line,) = ax.plot(S, mean, color=colour, linewidth=1.6)
        legend.setdefault(f"{step_cm(lv.step_length)} cm ({percent_text(lv.ratio)} %), n = {lv.cycles}", (patch, line))
    falls = [(lv, fall, colour) for lv, colour in zip(levels, colours, strict=True)
             if (fall := lv.fall) is not None and name in fall.indicators]
    limits = view_limits(bands, [fall_values(fall, name, indicator.scale)[1] for _, fall, _ in falls])
    ax.set_xlim(0.0, 1.0)
    if limits is not None:
        ax.set_ylim(*limits)
        for lv, fall, colour in falls:
            drawn = draw_fall(ax, fall, name, indicator, colour, limits)
            if drawn is not None:
                legend.setdefault(f"fall, {step_cm(lv.step_length)} cm: tipping at s = {drawn[1]:.2f}", drawn[0])
    ax.set_xlabel("normalised gait cycle, TO_R(n) to TO_R(n+1) (-)")
    panel = PANEL_LABELS.get(name)
    ax.set_ylabel(f"{indicator.title.split(':')[0]}{' ' + panel if panel else ''} ({indicator.unit})")
    ax.grid(True, linewidth=0.3)
    ticks = phase_ticks(windows)
    if ticks:
        top = ax.secondary_xaxis("top")
        top.set_xticks([p for p, _ in ticks], [n for _, n in ticks], fontsize=7)
        top.tick_params(length=3, pad=1)


def _wrapped(fig: Figure, text: str, renderer: RendererBase) -> Text:
    """`text` as a footnote at the figure's bottom left, wrapped (and re-wrapped if needed) to the figure width."""
    chars = int(fig.get_figwidth() * 72.0 / (0.55 * NOTE_SIZE))
    note = fig.text(0.0, 0.0, "", fontsize=NOTE_SIZE, ha="left", va="bottom", color="0.25", linespacing=1.25)
    while True:
        note.set_text("\n".join(textwrap.wrap(text, chars)))
        if note.get_window_extent(renderer).width <= fig.bbox.width - 2 * _px(fig, MARGIN) or chars < 20:
            return note
        chars -= 4


def _legend(fig: Figure, entries: dict[str, LegendHandle], renderer: RendererBase) -> Legend:
    """The figure legend, in as many columns as fit the figure width (placed later by `_below_axes`)."""
    ncol = len(entries)
    while True:
        # matplotlib's stubs take artists only; a tuple of them is drawn overlaid (HandlerTuple)
        legend: Legend = fig.legend(list(entries.values()), list(entries.keys()),  # type: ignore[call-overload]
                                    loc="lower center", ncol=ncol, fontsize=NOTE_SIZE, frameon=False,
                                    handlelength=2.4, columnspacing=1.2, borderaxespad=0.0)
        if ncol <= 1 or legend.get_window_extent(renderer).width <= fig.bbox.width - 2 * _px(fig, MARGIN):
            return legend
        legend.remove()
        ncol -= 1


def _px(fig: Figure, points: float) -> float:
    return points * fig.dpi / 72.0


def _below_axes(fig: Figure, entries: dict[str, LegendHandle], note: str) -> None:
    """Legend and footnote in a strip below the axes: the figure grows by the strip, the layout keeps it free."""
    canvas, engine = fig.canvas, fig.get_layout_engine()
    if not isinstance(canvas, FigureCanvasAgg) or not isinstance(engine, ConstrainedLayoutEngine):
        raise TypeError("a figure is laid out on an Agg canvas with constrained layout (`indicator_figure`)")
    renderer: RendererBase = canvas.get_renderer()  # type: ignore[no-untyped-call]  # unannotated in backend_agg
    text = _wrapped(fig, note, renderer)
    legend = _legend(fig, entries, renderer)
    margin = _px(fig, MARGIN)
    note_h = text.get_window_extent(renderer).height
    strip = margin + note_h + margin + legend.get_window_extent(renderer).height + margin
    fig.set_size_inches(fig.get_figwidth(), PANEL_SIZE[1] + strip / fig.dpi)
    height = fig.bbox.height
    text.set_position((margin / fig.bbox.width, margin / height))
    legend.set_bbox_to_anchor((0.5, (2 * margin + note_h) / height), transform=fig.transFigure)
    engine.set(rect=(0.0, strip / height, 1.0, 1.0 - strip / height))


def draw_indicator(fig: Figure, indicator: Indicator, levels: Sequence[LevelAnalysis]) -> bool:
    """Draw one indicator's panels into `fig` (constrained layout); False when no level has its curves."""
    if not any(name in lv.curves for lv in levels for name in indicator.curves):
        return False
    axes = fig.subplots(1, len(indicator.curves), squeeze=False)[0]
    windows = double_support_windows(levels)
    legend: dict[str, LegendHandle] = {}
    for ax, name in zip(axes, indicator.curves, strict=True):
        _panel(ax, indicator, name, levels, windows, legend)
    if windows:
        legend["double support"] = Patch(color="0.85")
    fig.suptitle(indicator.title)
    _below_axes(fig, legend, conventions.FIGURE_CAPTION + (" " + indicator.note if indicator.note else ""))
    return True


def indicator_figure(indicator: Indicator, levels: Sequence[LevelAnalysis]) -> Figure | None:
    """One indicator's figure on its own Agg canvas; None when no level has its curves."""
    fig = Figure(figsize=(PANEL_SIZE[0] * len(indicator.curves), PANEL_SIZE[1]), dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    return fig if draw_indicator(fig, indicator, levels) else None


def write_indicator(indicator: Indicator, levels: Sequence[LevelAnalysis], out_dir: Path) -> list[Path]:
    """Write `<stem>.png` and `<stem>.pdf` for one indicator; [] when there is nothing to plot."""
    fig = indicator_figure(indicator, levels)
    if fig is None:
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
