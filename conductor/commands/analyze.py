"""`i3sa analyze`: analyse recordings (`analysis.cli`), or with `--session ID` a stored session into the database.

One command: `analysis.cli.add_arguments` gives it the recordings' arguments (PATH... and --robot optional here,
since `--session` needs neither) and this module adds `--session` and `--nice`, so that `analysis` itself never
imports the conductor.
"""

from __future__ import annotations

import argparse
import os
import sys

from analysis import cli as recordings
from conductor.results.analysis_service import AnalysisError, analyze_session
from conductor.results.queries import find_session_id
from conductor.results.session_analysis import stored_trials
from db.errors import DatabaseUnavailable
from db.store import Store

SESSION_MODE = ("With `--session ID` it analyses a stored session's recordings instead, each with the level and "
                "outcome the database states, and keeps per-trial and per-level results in the database under the "
                "analysis version (PATH... and the options other than --nice do not apply then).")


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the `analyze` subcommand."""
    parser = sub.add_parser("analyze", help=recordings.HELP, description=f"{recordings.description()} {SESSION_MODE}")
    recordings.add_arguments(parser, required=False)
    parser.add_argument("--session", metavar="ID",
                        help="analyse this stored session (id, unique prefix or `latest`) into the database")
    parser.add_argument("--nice", type=int, default=0, metavar="N",
                        help="with --session: lower this process' CPU priority by N (background analyses use 10)")
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Analyse a stored session (`--session`), else the recordings PATH... (`analysis.cli.run`)."""
    if not args.session:
        if not args.paths or not args.robot:
            print("i3sa analyze: give PATH... and --robot CONFIG, or --session ID", file=sys.stderr)
            return 2
        return recordings.run(args)
    return run_session(args)


def run_session(args: argparse.Namespace) -> int:
    """Analyse the stored session `args.session` into the database; exit status 2 when it cannot be."""
    if args.nice > 0:
        os.nice(args.nice)
    try:
        with Store.open() as store:
            session_id = find_session_id(store, args.session)
            run_ = analyze_session(store, session_id)
            stored = next(r for r in store.analysis_runs(session_id) if r.id == run_.id)
            warnings = [f"trial {t.trial_id}: {w}" for t in stored_trials(stored.results) for w in t.warnings]
    except (AnalysisError, LookupError) as exc:
        print(f"i3sa analyze: {exc}", file=sys.stderr)
        return 2
    except DatabaseUnavailable:
        raise
    except Exception as exc:  # the analyzer failed: the failed run and its message are in the database
        print(f"i3sa analyze: analysis of {args.session} failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    for warning in warnings:  # the fall detector contradicting an outcome, partial trials not analysed
        print(f"i3sa analyze: warning: {warning}", file=sys.stderr)
    print(f"session {session_id}: analysis run #{run_.id} (version {run_.version}) {run_.status}: {run_.message}")
    return 0
