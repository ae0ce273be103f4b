"""`i3sa analyze --session ID`: analyse a stored session's recordings and keep the results in the database.

Registered after `analysis.cli`: it adds `--session` to that `analyze` command (whose PATH arguments then become
optional) and handles it, so that `analysis` itself never imports the conductor; alone it is the whole command.
"""

from __future__ import annotations

import argparse
import os
import sys

from conductor.results.analysis_service import AnalysisError, analyze_session
from conductor.results.queries import find_session_id
from conductor.results.session_analysis import stored_trials
from db.errors import DatabaseUnavailable
from db.store import Store


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add `--session` to `analyze` (or register `analyze` when analysis.cli is absent)."""
    parser = sub.choices.get("analyze")
    other = None
    if parser is None:
        parser = sub.add_parser("analyze", help="analyse a stored session and keep the results in the database",
                                description="Analyse a stored session's recordings and store per-trial and "
                                "per-level results with the analysis version.")
    else:
        other = parser.get_default("func")
        for action in parser._actions:  # PATH... and --robot are not needed with --session
            if action.required and action.dest not in ("help",):
                action.required = False
            if action.nargs == "+" and not action.option_strings:
                action.nargs = "*"
    parser.add_argument("--session", metavar="ID",
                        help="analyse this stored session (id, unique prefix or `latest`) into the database")
    parser.add_argument("--nice", type=int, default=0, metavar="N",
                        help="with --session: lower this process' CPU priority by N (background analyses use 10)")
    parser.set_defaults(func=lambda args: run(args, other))


def run(args: argparse.Namespace, other=None) -> int:
    """Analyse a stored session, or hand PATH... over to analysis.cli's `analyze`."""
    if not getattr(args, "session", None):
        if other is None:
            print("i3sa analyze: give --session ID", file=sys.stderr)
            return 2
        if not getattr(args, "paths", None) or not getattr(args, "robot", None):
            print("i3sa analyze: give PATH... and --robot CONFIG, or --session ID", file=sys.stderr)
            return 2
        return other(args)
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
