"""`i3sa report SESSION --out DIR`: the paper's figures (PNG + PDF) and Tables I and II (Markdown + CSV)."""

from __future__ import annotations

import argparse
from pathlib import Path

from analysis.progress import Progress
from conductor.commands import SESSION_HELP
from db.store import Store


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `report`."""
    parser = sub.add_parser("report", help="figures and tables of a session (PNG, PDF, Markdown, CSV)",
                            description="Write a session's report from its latest analysis: per indicator the "
                            "normalised gait cycle per step size with its 95 % band (PNG + PDF), Table I as run "
                            "and Table II as measured (Markdown + CSV).")
    parser.add_argument("session", help=SESSION_HELP)
    parser.add_argument("--out", required=True, type=Path, help="output directory")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the report; a session unknown or not analysed raises `ReportError` (exit status 2)."""
    from conductor.results.reports.report import write_report  # matplotlib: loaded only for this command

    with Store.open(readonly=True) as store:
        report = write_report(store, args.session, args.out, progress=Progress(label="figures"))
    print(f"session {report.session_id} (analysis {report.analysis_version}): {len(report.files)} files in {args.out}")
    for path in report.files:
        print(f"  {path}")
    return 0
