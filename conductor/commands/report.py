"""`i3sa report SESSION --out DIR`: the paper's figures (PNG + PDF) and Tables I and II (Markdown + CSV)."""

from __future__ import annotations

import argparse
import sys

from analysis.progress import Progress
from analysis.writable import require_writable
from conductor.commands import SESSION_HELP, out_dir, written_into


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `report`."""
    parser = sub.add_parser("report", help="figures and tables of a session (PNG, PDF, Markdown, CSV)",
                            description="Write a session's report from its latest analysis: per indicator the "
                            "normalised gait cycle per step size with its 95 % band (PNG + PDF), Table I as run "
                            "and Table II as measured (Markdown + CSV). A trial the analysis refused is left out and "
                            "named, with why, on stderr and under Table II; exit status 0, or 1 when trials were left "
                            "out, 2 when there is no report.")
    parser.add_argument("session", help=SESSION_HELP)
    parser.add_argument("--out", required=True, type=out_dir, help="output directory")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the report; a session unknown or not analysed raises `ReportError` (exit status 2), trials left out
    give exit status 1."""
    from conductor.results.reports.report import write_report  # matplotlib: loaded only for this command
    from db.store import Store

    require_writable(args.out)
    with Store.open(readonly=True) as store, written_into(args.out):
        report = write_report(store, args.session, args.out, progress=Progress(label="figures"))
    print(f"session {report.session_id} (analysis {report.analysis_version}): {len(report.files)} files in {args.out}")
    for path in report.files:
        print(f"  {path}")
    for line in report.left_out:
        print(f"i3sa report: left out: {line}", file=sys.stderr)
    return 1 if report.left_out else 0
