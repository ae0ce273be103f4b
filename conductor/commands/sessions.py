"""`i3sa sessions`, `i3sa show SESSION` and `i3sa trials [--robot R] [--ratio X] [--outcome O]`, each with `--json`."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from analysis.names import TABLE2_KEYS, TABLE2_LABELS, in_paper_units, paper_unit
from analysis.outcomes import STATED
from conductor.commands import SESSION_HELP
from conductor.text_safety import terminal_safe as one_line
from db.states import SESSION_STATES

if TYPE_CHECKING:
    from conductor.results.queries import TrialRow


def _ratio(text: str) -> float:
    from conductor.results.queries import parse_ratio

    try:
        return parse_ratio(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `sessions`, `show` and `trials`."""
    sessions = sub.add_parser("sessions", help="list the recorded sessions, newest first",
                              description="List the sessions in the database with their robot, operator, state, "
                              "trial counts and I3SA score.")
    sessions.add_argument("--robot", help="only this robot's sessions")
    sessions.add_argument("--state", choices=SESSION_STATES, help="only sessions in this state")
    sessions.add_argument("--json", action="store_true", help="print JSON")
    sessions.set_defaults(func=run_sessions)

    show = sub.add_parser("show", help="one session in detail: levels, trials, analysis runs",
                          description="Show one session: its score, the levels as run, every trial (with why it "
                          "was aborted, interrupted or voided, and its notes) and the analysis runs. SESSION is an "
                          "id, a unique prefix of one (dashes optional), or `latest` (the newest with trials).")
    show.add_argument("session", help=SESSION_HELP)
    show.add_argument("--json", action="store_true", help="print JSON")
    show.set_defaults(func=run_show)

    trials = sub.add_parser("trials", help="trials across all sessions, filtered",
                            description="List trials across all sessions (oldest first), with why a trial was "
                            "aborted, interrupted or voided, and its notes (JSON: abort_reason, invalid_reason, "
                            "notes, end_reason, outcome_reason, messages: recorded/expected/missing by the header "
                            "stamps).")
    trials.add_argument("--robot", help="only this robot's trials")
    trials.add_argument("--ratio", type=_ratio, help="only this step-length ratio (0.35, or 35 for percent)")
    trials.add_argument("--outcome", choices=(*STATED, "none"), help="only this outcome (none: not entered)")
    trials.add_argument("--json", action="store_true", help="print JSON")
    trials.set_defaults(func=run_trials)


def _pct(ratio: float | None) -> str:
    from analysis.ratios import percent_text
    return "-" if ratio is None else f"{percent_text(ratio)} %"


def run_sessions(args: argparse.Namespace) -> int:
    """Print the session summaries (text table or JSON)."""
    from conductor.results import queries
    from db.store import Store

    with Store.open(readonly=True) as store:
        rows = queries.list_sessions(store, robot=args.robot, state=args.state)
    if args.json:
        print(json.dumps(queries.as_json(rows), indent=2))
        return 0
    if not rows:
        print("no sessions")
        return 0
    print(f"{'session':<22} {'robot':<12} {'operator':<10} {'state':<10} {'trials':>6} {'ok':>3} {'fall':>4}  "
          f"{'highest':>7}  {'ended':>9}")
    for r in rows:
        ended = "-" if r.ended_ratio is None else f"{_pct(r.ended_ratio)} #{r.ended_attempt}"
        print(f"{r.id:<22} {one_line(r.robot):<12} {one_line(r.operator):<10} {r.state:<10} {r.trials:>6} "
              f"{r.successes:>3} {r.falls:>4}  "
              f"{_pct(r.highest_ratio):>7}  {ended:>9}")
    return 0


def run_show(args: argparse.Namespace) -> int:
    """Print one session in detail; exit status 2 for an unknown or ambiguous id."""
    from conductor.results import queries
    from db.store import Store

    try:
        with Store.open(readonly=True) as store:
            detail = queries.show_session(store, args.session)
    except LookupError as exc:
        print(f"i3sa show: {exc.args[0]}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(queries.as_json(detail), indent=2))
        return 0
    s = detail.summary
    print(f"session {s.id}: robot {one_line(s.robot)} (leg {s.leg_length} m), operator {one_line(s.operator)}, "
          f"{s.state}")
    print(f"  started {s.started_at}, ended {s.ended_at or '-'}; controller {one_line(detail.controller or '-')}")
    print(f"  score: highest ratio completed {_pct(s.highest_ratio)}; ended at {_pct(s.ended_ratio)}"
          f"{'' if s.ended_attempt is None else f' attempt {s.ended_attempt}'}")
    if detail.operator_notes:
        print(f"  notes: {one_line(detail.operator_notes)}")
    print(f"\n{'% leg':>5}  {'step length':>11}  {'steps':>5}  {'step time':>9}  {'ok':>3} {'fall':>4} {'other':>5}")
    for lv in detail.levels:
        print(f"{lv.ratio * 100:>5.0f}  {lv.step_length * 100:>8.2f} cm  {lv.step_count:>5}  {lv.step_time:>7.2f} s  "
              f"{lv.successes:>3} {lv.falls:>4} {lv.uncounted:>5}")
    print(f"\n{'trial':>6}  {'% leg':>5}  {'try':>3}  {'#':>2}  {'state':<9} {'outcome':<11} bag")
    for t in detail.trials:
        print(f"{t.id:>6}  {t.ratio * 100:>5.0f}  {t.attempt:>3}  {t.trial_number:>2}  {t.state:<9} "
              f"{t.outcome or '-':<11} {one_line(t.bag_path or '-')}")
        _why(t)
    if detail.table2:
        print(f"\nTable II (analysis {detail.analysis_version}; mean over gait cycles, cm, cm/s, 1/s)")
        widths = [len(TABLE2_LABELS[key]) for key in TABLE2_KEYS]
        print(f"{'% leg':>5}  {'cycles':>6}  " + "  ".join(f"{TABLE2_LABELS[k]:>{w}}" for k, w in zip(TABLE2_KEYS, widths, strict=True)))
        for row in detail.table2:
            cells = []
            for key in TABLE2_KEYS:
                value = in_paper_units(key, row.mean.get(key))
                cells.append("-" if value is None else f"{value:.{paper_unit(key)[2]}f}")
            print(f"{row.ratio * 100:>5.0f}  {row.cycles:>6}  " + "  ".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True)))
    print(f"\n{detail.events} events; analysis runs: "
          + (", ".join(f"#{r.id} v{r.version} {r.status} ({r.results} results)" for r in detail.analysis_runs) or "none"))
    return 0


def run_trials(args: argparse.Namespace) -> int:
    """Print the filtered trials across sessions."""
    from conductor.results import queries
    from db.store import Store

    with Store.open(readonly=True) as store:
        rows = queries.find_trials(store, robot=args.robot, ratio=args.ratio, outcome=args.outcome)
    if args.json:
        print(json.dumps(queries.as_json(rows), indent=2))
        return 0
    if not rows:
        print("no trials")
        return 0
    print(f"{'trial':>6}  {'session':<22} {'robot':<12} {'% leg':>5}  {'try':>3}  {'outcome':<11} bag")
    for t in rows:
        print(f"{t.id:>6}  {t.session_id:<22} {one_line(t.robot):<12} {t.ratio * 100:>5.0f}  {t.attempt:>3}  "
              f"{t.outcome or '-':<11} {one_line(t.bag_path or '-')}")
        _why(t)
    return 0


def _why(t: TrialRow) -> None:
    """The lines under a trial: why it was aborted, interrupted or voided, its recording's losses, and the
    operator's notes (each one line: a robot's multi-line message cannot pose as another trial's row)."""
    if t.reason:
        print(f"{'':>8}{t.outcome}: {one_line(t.reason)}")
    if t.messages.get("missing"):
        print(f"{'':>8}recording: {t.messages['missing']} of {t.messages['expected']} messages missing"
              + "".join(f"; {one_line(name)} {c['missing']} of {c['expected']}"
                        for name, c in t.messages["lossy_topics"].items()))
    if t.notes:
        print(f"{'':>8}notes: {one_line(t.notes)}")
