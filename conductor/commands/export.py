"""`i3sa export SESSION --out DIR`: the session as an EUROBENCH dataset, with the reference PI's input layout.

`--out` names a directory (an empty path or a file is refused); an earlier export of the same session there is
replaced, another session's only with `--force` (the dataset itself is written whole or not at all:
`conductor/results/eurobench/output_dir.py`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from analysis.progress import Progress
from analysis.writable import require_writable
from conductor.commands import SESSION_HELP, out_dir, written_into
from i3sa_errors import I3saError

INDEX = "index.yaml"
DEFAULT_RATE_HZ = 200.0
"""The analysis' own resampling rate (`analysis.pipeline.AnalysisSettings.rate`; not imported: it loads numpy)."""
MAX_RATE_HZ = 2000.0
"""Above the fastest sensor stream of a walking robot (1 kHz force-torque): more would only interpolate."""


class ExportFolderRefused(ValueError, I3saError):
    """`--out` holds the export of another session, and `--force` was not given."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `export`."""
    parser = sub.add_parser("export", help="write a session as an EUROBENCH dataset (CSV ;, YAML, PI files)",
                            description="Write a session's successful and fall trials as an EUROBENCH dataset: "
                            "cond_Y_run_Z_<type>.csv, gait events, condition_Y.yaml, robot_info.yaml and the model, "
                            "one PI YAML per indicator and trial, and eb_hum_bench/ (pos/vel/acc/trq/ftl/ftr.csv, "
                            "robot.yaml, gaitEvents.yaml) for the EUROBENCH reference code. A trial whose recording "
                            "is missing or refused is left out and named, with why, on stderr and in index.yaml. The "
                            "dataset is built beside DIR and renamed into place when complete, so a failed export "
                            "leaves nothing; DIR must be new, empty or a previous export of this session (then "
                            "replaced; another session's only with --force). index.yaml gives the rate and, per run, the "
                            "columns derived rather than recorded and how. Exit status 0, or 1 when trials were "
                            "left out, 2 when nothing was exported.")
    parser.add_argument("session", help=SESSION_HELP)
    parser.add_argument("--out", required=True, type=out_dir, help="output directory")
    parser.add_argument("--force", action="store_true", help="replace an export of another session in --out")
    parser.add_argument("--workers", type=_workers, help="parallel processes (default: all usable cores)")
    parser.add_argument("--rate", type=_rate, default=DEFAULT_RATE_HZ, metavar="HZ",
                        help=f"samples per second of every CSV (default {DEFAULT_RATE_HZ:g}: the rate i3sa analyses "
                        "at, so the files give the stored figures again; the reference's REEM-C data are 50 Hz, "
                        "--rate 50 matches them)")
    parser.add_argument("--pi", action="store_true",
                        help="also write each run's reference PI files (run_i3sa, the protocol's names) in "
                        "eb_hum_bench/cond_Y_run_Z/pi/")
    parser.set_defaults(func=run)



def _rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a rate in Hz, got {text!r}") from None
    if not 1.0 <= value <= MAX_RATE_HZ:
        raise argparse.ArgumentTypeError(f"expected a rate from 1 to {MAX_RATE_HZ:g} Hz, got {text}")
    return value


def _workers(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of processes >= 1, got {text}")
    return value


def exported_session(folder: Path) -> str | None:
    """The session id of the i3sa export in `folder`, None when it holds none (or an index that does not say)."""
    import yaml

    index = folder / INDEX
    try:
        doc = yaml.safe_load(index.read_text(encoding="utf-8")) if index.is_file() else None
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None
    return doc["session"] if isinstance(doc, dict) and isinstance(doc.get("session"), str) else None


def check_replaced_session(out: Path, session_id: str, force: bool) -> None:
    """Raise `ExportFolderRefused` when `out` holds another session's export and `force` is not given."""
    previous = exported_session(out) if out.is_dir() else None
    if previous is not None and previous != session_id and not force:
        raise ExportFolderRefused(f"--out {out} holds the export of session {previous}, not of session "
                                  f"{session_id}: choose another directory, or give --force to replace it")


def run(args: argparse.Namespace) -> int:
    """Write the dataset; a session that cannot be exported raises `ExportError` (exit status 2), trials left out
    give exit status 1."""
    from analysis.pipeline import AnalysisSettings
    from analysis.ratios import percent_text
    from conductor.results.eurobench.dataset import ExportError, export_session  # loads Pinocchio
    from conductor.results.queries import load_session
    from db.store import Store

    require_writable(args.out)
    with Store.open(readonly=True) as store, written_into(args.out):
        try:
            session_id = load_session(store, args.session).id
        except LookupError as exc:
            raise ExportError(str(exc.args[0])) from None
        check_replaced_session(args.out, session_id, args.force)
        result = export_session(store, session_id, args.out, settings=AnalysisSettings(rate=args.rate),
                                workers=args.workers, pi=args.pi, progress=Progress(label="exporting runs"))
    version = result.analysis_version or "none stored (no PI files; run `i3sa analyze --session` first)"
    print(f"session {result.session_id}: {len(result.runs)} runs, {result.files} files in {result.out}; "
          f"analysis {version}")
    for r in result.runs:
        print(f"  cond_{r.condition}_run_{r.run}: trial {r.trial_id}, {percent_text(r.ratio)} %, {r.outcome}")
    for line in result.left_out:
        print(f"i3sa export: left out: {line}", file=sys.stderr)
    return 1 if result.left_out else 0
