"""`i3sa analyze`: analyse recordings (`analysis.cli`), or with `--session ID` a stored session into the database.

One command: `analysis.cli.add_arguments` gives it the recordings' arguments (PATH... and --robot optional here,
since `--session` needs neither) and this module adds `--session` and `--nice`, so that `analysis` itself never
imports the conductor.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys

from analysis import cli as recordings
from db.errors import DatabaseUnavailable
from i3sa_errors import user_message

log = logging.getLogger("i3sa.analyze")

SESSION_MODE = ("With `--session ID` it analyses a stored session's recordings instead, each with the level and "
                "outcome the database states, and keeps per-trial and per-level results in the database under the "
                "analysis version (PATH... and the options other than --nice do not apply then); a trial whose "
                "recording is missing or refused is kept as refused, named on stderr with why, and left out, with "
                "the same exit status: 0 all analysed, 1 some refused, 2 none.")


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
    """Analyse the stored session `args.session` into the database: exit status 0 all analysed, 1 some trials
    refused (named on stderr), 2 when it cannot be analysed at all."""
    from analysis.ratios import percent_text
    from conductor.results.analysis_service import AnalysisError, analyze_session
    from conductor.results.queries import find_session_id
    from conductor.results.session_analysis import stored_trials
    from db.store import Store

    if args.nice > 0:
        os.nice(args.nice)
    try:
        with Store.open() as store:
            session_id = find_session_id(store, args.session)
            run_ = analyze_session(store, session_id)
            stored = next(r for r in store.analysis_runs(session_id) if r.id == run_.id)
            trials = stored_trials(stored.results)
    except (AnalysisError, LookupError) as exc:
        print(f"i3sa analyze: {exc}", file=sys.stderr)
        return 2
    except DatabaseUnavailable:
        raise
    except Exception as exc:  # the analyzer failed: the failed run and its message are in the database
        log.debug("analysis of %s failed", args.session, exc_info=True)
        print(f"i3sa analyze: analysis of {args.session} failed: {user_message(exc)}", file=sys.stderr)
        return 2
    quiet = getattr(args, "quiet", False)  # `i3sa -q analyze --session`: errors and refusals only
    for t in () if quiet else trials:  # the fall detector contradicting an outcome, partial trials, the lag
        for warning in t.warnings:
            print(f"i3sa analyze: warning: trial {t.trial_id}: {warning}", file=sys.stderr)
        for note in t.notes:
            print(f"i3sa analyze: note: trial {t.trial_id}: {note}", file=sys.stderr)
    refused = [t for t in trials if t.refused]
    for t in refused:
        print(f"i3sa analyze: refused: trial {t.trial_id} ({t.outcome} at {percent_text(t.ratio)} %): {t.refused}",
              file=sys.stderr)
    print(f"session {session_id}: analysis run #{run_.id} (version {run_.version}) {run_.status}: {run_.message}")
    return 1 if refused else 0
