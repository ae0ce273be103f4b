"""`i3sa export SESSION --out DIR`: the session as an EUROBENCH dataset, with the reference PI's input layout."""

from __future__ import annotations

import argparse
from pathlib import Path

from analysis.progress import Progress
from conductor.commands import SESSION_HELP
from db.store import Store


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `export`."""
    parser = sub.add_parser("export", help="write a session as an EUROBENCH dataset (CSV ;, YAML, PI files)",
                            description="Write a session's successful and fall trials as an EUROBENCH dataset: "
                            "cond_Y_run_Z_<type>.csv, gait events, condition_Y.yaml, robot_info.yaml and the model, "
                            "one PI YAML per indicator and trial, and eb_hum_bench/ (pos/vel/acc/trq/ftl/ftr.csv, "
                            "robot.yaml, gaitEvents.yaml) for the EUROBENCH reference code.")
    parser.add_argument("session", help=SESSION_HELP)
    parser.add_argument("--out", required=True, type=Path, help="output directory")
    parser.add_argument("--workers", type=_workers, help="parallel processes (default: all usable cores)")
    parser.set_defaults(func=run)


def _workers(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of processes >= 1, got {text}")
    return value


def run(args: argparse.Namespace) -> int:
    """Write the dataset; a session that cannot be exported raises `ExportError` (exit status 2)."""
    from conductor.results.eurobench.dataset import export_session  # loads Pinocchio: only for this command

    with Store.open(readonly=True) as store:
        result = export_session(store, args.session, args.out, workers=args.workers,
                                progress=Progress(label="exporting runs"))
    version = result.analysis_version or "none stored (no PI files; run `i3sa analyze --session` first)"
    print(f"session {result.session_id}: {len(result.runs)} runs, {result.files} files in {result.out}; "
          f"analysis {version}")
    for r in result.runs:
        print(f"  cond_{r.condition}_run_{r.run}: trial {r.trial_id}, {r.ratio * 100:.0f} %, {r.outcome}")
    return 0
