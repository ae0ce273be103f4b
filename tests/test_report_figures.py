"""The report's figures as a reviewer reads them: every text inside the figure, the tipping label inside its axes,
no negative zeros, the fall drawn up to its own tipping fraction, and axis limits set by the successful bands."""

from __future__ import annotations

import dataclasses
import re
from unittest import mock

import numpy as np
import pytest
from level_curves import S, level
from matplotlib.lines import Line2D
from matplotlib.text import Annotation, Text

from conductor.results.reports.figures import INDICATORS, indicator_figure

NEGATIVE_ZERO = re.compile(r"[-\u2212]0(?:\.0+)?(?![0-9.])")
FALLS = {  # name -> (tipping fraction, dive of the fall in curve amplitudes)
    "paper": (0.62, 0.0),
    "late, far off the bands": (0.97, 12.0),
    "at the cycle's end": (1.0, 3.0),
}


def levels_with_fall(tip: float, dive: float) -> list:
    return [level(k, 0.8585, fall=(k == 4), trial_id=7, tip=tip, dive=dive) for k in range(5)]


def early_near_zero_fall(tip: float = 0.08) -> list:
    """Levels with an early fall that ends a hair below zero in every indicator (printed -0.00 if careless)."""
    levels = levels_with_fall(tip, 0.0)
    fall = levels[-1].fall
    keep = int(np.count_nonzero(S <= tip + 1e-9))
    end = np.concatenate([np.linspace(0.3, -1e-6, keep), np.full(S.size - keep, np.nan)])
    ends = {n: tuple(end) for n in fall.indicators}
    levels[-1] = dataclasses.replace(levels[-1], fall=dataclasses.replace(fall, indicators=ends))
    return levels


def drawn_texts(fig):
    """(renderer, [(string, Text artist)]) of every text line the Agg renderer actually draws for `fig`.

    The renderer's `draw_text` sees each line; a multi-line text passes no artist, so `Text.draw` says whose it is.
    """
    renderer = fig.canvas.get_renderer()
    drawn, current = [], []
    draw_text, text_draw = renderer.draw_text, Text.draw

    def record(gc, x, y, s, prop, angle, ismath=False, mtext=None):
        drawn.append((s, mtext if mtext is not None else current[-1]))
        return draw_text(gc, x, y, s, prop, angle, ismath=ismath, mtext=mtext)

    def draw(self, rend):
        current.append(self)
        try:
            return text_draw(self, rend)
        finally:
            current.pop()

    renderer.draw_text = record
    with mock.patch.object(Text, "draw", draw):
        fig.canvas.draw()
    assert fig.canvas.get_renderer() is renderer
    return renderer, drawn


def inside(inner, outer, tol: float = 0.5) -> bool:
    return (inner.x0 >= outer.x0 - tol and inner.x1 <= outer.x1 + tol
            and inner.y0 >= outer.y0 - tol and inner.y1 <= outer.y1 + tol)


def every_figure(levels):
    for ind in INDICATORS:
        fig = indicator_figure(ind, levels)
        assert fig is not None, ind.stem
        yield ind, fig


@pytest.mark.parametrize("levels", [pytest.param(levels_with_fall(*f), id=name) for name, f in FALLS.items()]
                         + [pytest.param(early_near_zero_fall(), id="early, ends at -1e-6")])
@pytest.mark.slow
def test_every_text_inside_the_figure_and_the_tipping_label_inside_its_axes(levels):
    for ind, fig in every_figure(levels):
        renderer, drawn = drawn_texts(fig)
        strings = [s for s, _ in drawn]
        assert any(isinstance(t, Annotation) for _, t in drawn), f"{ind.stem}: no tipping-point label drawn"
        assert fig.legends and all(t.get_text() in strings for t in fig.legends[0].get_texts()), ind.stem
        for s, text in drawn:
            box = text.get_window_extent(renderer)
            assert inside(box, fig.bbox), f"{ind.stem}: {s!r} at {box} leaves the figure {fig.bbox}"
            assert not NEGATIVE_ZERO.search(s), f"{ind.stem}: negative zero in {s!r}"
            if isinstance(text, Annotation):
                ax = next(a for a in fig.axes if text in a.texts)
                assert inside(box, ax.get_window_extent(renderer)), f"{ind.stem}: {s!r} leaves its axes"


def fall_lines(ax) -> tuple[Line2D, Line2D]:
    """(the dashed fall curve, the × of its tipping point) drawn in `ax`."""
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    cross = [ln for ln in ax.get_lines() if ln.get_marker() == "x"]
    assert len(dashed) == 1 and len(cross) == 1
    return dashed[0], cross[0]


@pytest.mark.parametrize("tip", [0.08, 0.30, 0.62, 0.975, 1.0])
def test_fall_drawn_up_to_its_tipping_fraction(tip):
    levels = levels_with_fall(tip, 0.0)
    fig = indicator_figure(INDICATORS[0], levels)
    dashed, cross = fall_lines(fig.axes[0])
    x = np.asarray(dashed.get_xdata(), dtype=float)[np.isfinite(np.asarray(dashed.get_ydata(), dtype=float))]
    last = S[S <= tip + 1e-9][-1]
    assert x.max() == pytest.approx(last) and x.min() == pytest.approx(0.0)
    assert cross.get_xdata()[0] == pytest.approx(last)
    y = levels[-1].fall.indicators["d_bp"][int(round(last * 100))] * 100
    assert cross.get_ydata()[0] == pytest.approx(y)
    legend = " ".join(t.get_text() for t in fig.legends[0].get_texts())
    assert f"s = {tip:.2f}" in legend


def test_fall_values_past_the_tipping_fraction_are_not_drawn():
    """A fall curve that still holds values after its tipping fraction is cut there, not stretched to s = 1."""
    levels = levels_with_fall(1.0, 0.0)
    fall = dataclasses.replace(levels[-1].fall, tipping=0.45)
    levels[-1] = dataclasses.replace(levels[-1], fall=fall)
    dashed, cross = fall_lines(indicator_figure(INDICATORS[0], levels).axes[0])
    y = np.asarray(dashed.get_ydata(), dtype=float)
    assert np.asarray(dashed.get_xdata(), dtype=float)[np.isfinite(y)].max() == pytest.approx(0.45)
    assert cross.get_xdata()[0] == pytest.approx(0.45)


def band_range(levels, name: str, scale: float) -> tuple[float, float]:
    lo = min(np.nanmin(np.asarray(lv.curves[name].low)) for lv in levels) * scale
    hi = max(np.nanmax(np.asarray(lv.curves[name].high)) for lv in levels) * scale
    return lo, hi


def test_axis_limits_follow_the_bands_and_an_off_scale_fall_is_marked():
    levels = levels_with_fall(0.97, 12.0)
    ind = next(i for i in INDICATORS if i.stem == "foot_omega")
    fig = indicator_figure(ind, levels)
    renderer, drawn = drawn_texts(fig)
    for ax, name in zip(fig.axes, ind.curves, strict=True):
        lo, hi = band_range(levels, name, ind.scale)
        y0, y1 = ax.get_ylim()
        assert y0 <= lo and y1 >= hi, "a band is cut"
        assert (y1 - y0) < 2.0 * (hi - lo), "the limits are not set by the bands"
        fall_min = np.nanmin(np.asarray(levels[-1].fall.indicators[name])) * ind.scale
        assert fall_min < y0, "fixture: the fall should leave the bands"
        shown = [float(v.replace("\u2212", "-")) for t in ax.texts if t.get_visible()
                 for v in re.findall(r"[-\u2212]?\d+\.?\d*", t.get_text())]
        assert any(v == pytest.approx(fall_min, rel=0.01) for v in shown), \
            f"{name}: the fall's off-scale value {fall_min:.1f} is not shown ({shown})"
        _, cross = fall_lines(ax)
        assert y0 <= cross.get_ydata()[0] <= y1, "the × is drawn off the axes"
