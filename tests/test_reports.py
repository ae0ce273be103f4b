"""`i3sa report`: Tables I and II in the paper's units, one PNG + PDF per indicator with bands, shading, fall mark."""

from __future__ import annotations

import csv
import dataclasses
import io
import os

import numpy as np
import pytest
from level_curves import level
from matplotlib.image import imread
from session_rows import make_robot, make_session

from conductor.results.analysis_service import analyze_session
from conductor.results.reports.figures import INDICATORS
from conductor.results.reports.report import ReportError, write_report
from conductor.results.reports.tables import table2_csv, table2_markdown
from conductor.results.session_analysis import SessionAnalysis, TrialAnalysis
from db.store import Store
from tests.cli_run import i3sa

PAPER = ["success"] * 12 + ["success", "success", "fall"]


def paper_analyzer(config, trials):
    fall_id = next(t.trial_id for t in trials if t.outcome == "fall")
    levels = tuple(level(k, 0.8585, fall=(k == 4), trial_id=fall_id) for k in range(5))
    return SessionAnalysis(tuple(TrialAnalysis(t.trial_id, t.ratio, t.outcome, {}) for t in trials), levels)


@pytest.fixture
def analysed(db_url, tmp_path):
    store = Store.open(db_url)
    session = make_session(store, make_robot(store, "reemc", 0.8585), PAPER)
    for trial in store.trials(session.id):
        (tmp_path / "bags" / str(trial.id)).mkdir(parents=True)
        store.update_trial(trial.id, bag_path=str(tmp_path / "bags" / str(trial.id)))
    analyze_session(store, session.id, analyzer=paper_analyzer, version="1.0")
    yield store, session
    store.close()


def test_table2_in_paper_units_and_si_csv():
    levels = [level(0, 0.8585), level(3, 0.8585)]
    md = table2_markdown(levels)
    assert ("| 17.17 (20 %) | 12 | 1.69 ± 0.20 | -5.93 ± 1.00 | -6.06 ± 1.00 | 4.01 ± 0.50 | 0.0350 ± 0.0040 | "
            "0.0460 ± 0.0040 | 0.0100 ± 0.0010 |") in md
    rows = list(csv.DictReader(io.StringIO(table2_csv(levels))))
    assert float(rows[1]["min_d_bc_mean"]) == pytest.approx(-0.0593 - 0.09)
    assert float(rows[1]["step_length_m"]) == pytest.approx(0.35 * 0.8585, abs=1e-6)


def test_table2_sd_keeps_two_significant_figures_and_no_negative_zero():
    """The simulated robot's momenta have SDs of a few 1e-4: never `± 0.000`; a mean of -1e-7 m prints 0.00."""
    lv = dataclasses.replace(level(0, 0.5), table2={
        "min_d_bp": (-1e-7, 0.0), "min_d_bc": (-0.0123, 0.000041), "max_dd_bf": (-0.0537, None),
        "max_abs_am_x": (0.00412, 0.00031), "max_abs_am_y": (0.0123456, 0.0000123), "max_abs_am_z": (0.5, 0.25)})
    md = table2_markdown([lv])
    head = next(line for line in md.splitlines() if line.startswith("| step length"))
    assert head.count("(cm)") == 4 and head.count("(cm/s)") == 1 and head.count("(1/s)") == 3
    row = next(line for line in md.splitlines() if line.startswith("| 10.00"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2:] == ["0.00 ± 0.00", "-1.2300 ± 0.0041", "-", "-5.37", "0.00412 ± 0.00031",
                         "0.012346 ± 0.000012", "0.500 ± 0.250"]
    assert "-0.00" not in md and "over t ± 48 ms" in md and "negative when the FPE approaches the edge" in md


@pytest.mark.slow
def test_report_writes_tables_and_every_figure(analysed, tmp_path):
    store, session = analysed
    out = tmp_path / "report"
    report = write_report(store, session.id, out)
    names = {p.name for p in report.files}
    for ind in INDICATORS:
        assert {f"{ind.stem}.png", f"{ind.stem}.pdf"} <= names
    table1 = (out / "table1.md").read_text()
    assert "| 35 | 30.04 | 14 | 1.00 | 4.21 | 3 | 0 | 0 |" in table1  # 0.35 x 0.8585 m = 30.0475 cm, truncated
    assert "| 40 | 34.34 | 12 | 1.00 | 4.12 | 2 | 1 | 0 |" in table1
    rows = [line for line in (out / "table2.md").read_text().splitlines() if line.startswith("| ") and "%)" in line]
    assert [row.split(" %)")[0] for row in rows] == ["| 17.17 (20", "| 21.46 (25", "| 25.75 (30", "| 30.04 (35",
                                                    "| 34.34 (40"]
    assert (out / "d_bc.pdf").read_bytes().startswith(b"%PDF")
    img = imread(out / "d_bp.png")[..., :3]
    grey = np.all(np.abs(img - 0.85) < 0.01, axis=-1)  # the double-support shading
    black = np.all(img < 0.05, axis=-1)  # text, axes and the x of the tipping point
    assert grey.mean() > 0.03 and black.any()


def test_report_needs_an_analysis(db_url, tmp_path):
    store = Store.open(db_url)
    session = make_session(store, make_robot(store, "r", 0.5), ["success"])
    with pytest.raises(ReportError, match="no successful analysis"):
        write_report(store, session.id, tmp_path)
    store.close()
    env = dict(os.environ, I3SA_DATABASE_URL=db_url)
    out = i3sa("report", session.id, "--out", str(tmp_path), env=env)
    assert out.returncode == 2 and "i3sa analyze --session" in out.stderr


@pytest.mark.slow
def test_a_report_of_an_analysis_made_mid_session_names_the_trials_it_does_not_cover(analysed, tmp_path):
    store, session = analysed
    trial = store.create_trial(session.id, level_index=4, ratio=0.40, step_length=0.40 * 0.8585, step_count=12,
                               step_time=1.0, attempt=3, trial_number=16)
    store.update_trial(trial.id, state="reset", outcome="success")
    report = write_report(store, session.id, tmp_path / "report")
    assert report.not_analysed == (f"trial {trial.id} (success at 40 %)",)
    assert any("recorded after analysis run" in line and "i3sa analyze --session" in line for line in report.left_out)
    assert f"trial {trial.id} (success at 40 %)" in (tmp_path / "report" / "table2.md").read_text()
