"""Pointwise t-distribution bands and the Table II extrema over the [TO_R, TO_L) window."""

import numpy as np
from scipy import stats

from analysis.aggregate import band, summarise_table2, table2_row
from analysis.cycles import Cycle
from analysis.names import TABLE2_KEYS


def test_band_is_the_t_interval_of_the_mean():
    rng = np.random.default_rng(0)
    curves = rng.normal(1.0, 0.2, size=(5, 101))
    b = band(curves)
    mean, sd = curves.mean(axis=0), curves.std(axis=0, ddof=1)
    np.testing.assert_allclose(b.mean, mean)
    np.testing.assert_allclose(b.sd, sd)
    np.testing.assert_allclose(b.high - b.mean, 2.7764451051977987 * sd / np.sqrt(5))
    assert np.isclose(stats.t.ppf(0.975, 4), 2.7764451051977987)


def test_band_skips_nan_pointwise():
    curves = np.ones((3, 101))
    curves[0, 50:] = np.nan  # a fall curve ends half-way
    curves[1] = 3.0
    b = band(curves)
    assert b.n[10] == 3 and b.n[60] == 2
    assert np.isclose(b.mean[10], 5 / 3) and np.isclose(b.mean[60], 2.0)


def test_table2_row_uses_the_right_swing_and_following_ds_only():
    n = 100
    series = {k: np.zeros(n) for k in ("d_bp", "d_bc", "d_bf", "dd_bf", "am_x", "am_y", "am_z")}
    cycle = Cycle(start=10, td_r=30, to_l=40, td_l=70, stop=80)
    series["d_bp"][35] = -0.02
    series["d_bp"][50] = -0.5  # in SS-R: outside the window
    series["am_y"][12] = -0.07
    series["dd_bf"][39] = 0.04
    series["dd_bf"][40] = 0.9  # TO_L sample itself is excluded
    row = table2_row(series, cycle)
    assert row["min_d_bp"] == -0.02 and row["max_abs_am_y"] == 0.07 and row["max_dd_bf"] == 0.04
    assert set(row) == set(TABLE2_KEYS)


def test_summary_mean_and_sd():
    rows = [dict.fromkeys(TABLE2_KEYS, v) for v in (1.0, 2.0, 4.0)]
    s = summarise_table2(rows)
    assert np.isclose(s["min_d_bf"]["mean"], 7 / 3) and np.isclose(s["min_d_bf"]["sd"], np.std([1, 2, 4], ddof=1))


def test_max_dd_bf_is_signed_and_skips_unsupported_samples():
    """The FPE only moving outward gives a negative maximum (not |·|); NaN (no supported derivative) is skipped."""
    n = 100
    series = {k: np.zeros(n) for k in ("d_bp", "d_bc", "d_bf", "am_x", "am_y", "am_z")}
    cycle = Cycle(start=10, td_r=30, to_l=40, td_l=70, stop=80)
    dd = np.full(n, np.nan)
    dd[12:28] = np.linspace(-0.4, -0.1, 16)  # right swing, phase ends unsupported
    dd[32:38] = -0.05  # DS after TD_R
    dd[45] = 0.3  # SS-R: outside the window
    row = table2_row(series | {"dd_bf": dd}, cycle)
    assert row["max_dd_bf"] == -0.05
    row = table2_row(series | {"dd_bf": np.full(n, np.nan)}, cycle)
    assert np.isnan(row["max_dd_bf"])
    summary = summarise_table2([row, dict(row, max_dd_bf=0.2)])["max_dd_bf"]
    assert summary["n"] == 1 and summary["mean"] == 0.2 and np.isnan(summary["sd"])
