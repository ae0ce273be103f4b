"""`i3sa rank [--json]`: robots ranked across all their sessions (the rule is in conductor/results/ranking.py and the README)."""

from __future__ import annotations

import argparse
import json

from analysis.names import LABELS


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `rank`."""
    parser = sub.add_parser("rank", help="rank robots across sessions (I3SA score, then normalised margins)",
                            description="Rank robots over all their concluded sessions: highest ratio completed, "
                            "then successes at the level where the best session ended, then min d_BC, d_BF, d_BP "
                            "divided by leg length at the highest level every robot has analysed.")
    parser.add_argument("--robot", action="append", help="rank only these robots (repeatable)")
    parser.add_argument("--include-active", action="store_true", help="count sessions still active too")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(func=run)


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def _pct(ratio: float | None) -> str:
    from analysis.ratios import percent_text
    return "-" if ratio is None else f"{percent_text(ratio)} %"


MARGINS = ("d_bc", "d_bf", "d_bp")


def margins_line(common_ratio: float | None) -> str:
    """What the margin columns are: min d_BC, d_BF, d_BP over leg length at the level every robot has analysed."""
    from analysis.ratios import percent_text
    if common_ratio is None:
        return "margins / leg length (/l): no level that every robot has analysed"
    return f"margins / leg length (/l) at {percent_text(common_ratio)} %, the highest level all robots have analysed"


def table_lines(ranking) -> list[str]:
    """The ranking as text: what the margins are, the header, one row per robot (the robot column as wide as
    the longest name)."""
    width = max(14, *(len(r.robot) for r in ranking.robots))
    lines = [margins_line(ranking.common_ratio),
             f"{'#':>2}  {'robot':<{width}} {'sessions':>8}  {'highest':>7}  {'ended':>5}  {'ok@end':>6}  "
             + "  ".join(f"{LABELS[k] + '/l':>7}" for k in MARGINS)]
    for r in ranking.robots:
        margins = "  ".join(f"{_fmt(r.margins.get(f'min_{k}_per_leg')):>7}" for k in MARGINS)
        lines.append(f"{r.rank:>2}  {r.robot:<{width}} {r.sessions:>8}  {_pct(r.highest_ratio):>7}  "
                     f"{_pct(r.ended_ratio):>5}  {r.successes_at_end:>6}  {margins}")
    return lines


def run(args: argparse.Namespace) -> int:
    """Print the ranking (text table or JSON)."""
    from conductor.results.queries import as_json
    from conductor.results.ranking import rank_store
    from db.store import Store

    with Store.open(readonly=True) as store:
        ranking = rank_store(store, robots=args.robot, include_active=args.include_active)
    if args.json:
        print(json.dumps(as_json(ranking), indent=2))
        return 0
    if not ranking.robots:
        print("no concluded sessions to rank")
        return 0
    for line in table_lines(ranking):
        print(line)
    return 0
