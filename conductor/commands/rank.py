"""`i3sa rank [--json]`: robots ranked across all their sessions (the rule is in conductor/results/ranking.py and the README)."""

from __future__ import annotations

import argparse
import json

from analysis.names import LABELS
from conductor.results.queries import as_json
from conductor.results.ranking import rank_store
from db.store import Store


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
    return "-" if ratio is None else f"{ratio * 100:.0f} %"


def run(args: argparse.Namespace) -> int:
    """Print the ranking (text table or JSON)."""
    with Store.open(readonly=True) as store:
        ranking = rank_store(store, robots=args.robot, include_active=args.include_active)
    if args.json:
        print(json.dumps(as_json(ranking), indent=2))
        return 0
    if not ranking.robots:
        print("no concluded sessions to rank")
        return 0
    common = "none" if ranking.common_ratio is None else f"{ranking.common_ratio * 100:.0f} %"
    print(f"margins at the common level: {common} of leg length (margin / leg length)")
    print(f"{'#':>2}  {'robot':<14} {'sessions':>8}  {'highest':>7}  {'ended':>5}  {'ok@end':>6}  "
          + "  ".join(f"{LABELS[k] + '/l':>7}" for k in ("d_bc", "d_bf", "d_bp")))
    for r in ranking.robots:
        m = r.margins
        print(f"{r.rank:>2}  {r.robot:<14} {r.sessions:>8}  {_pct(r.highest_ratio):>7}  "
              f"{_pct(r.ended_ratio):>5}  {r.successes_at_end:>6}  {_fmt(m.get('min_d_bc_per_leg')):>7}  "
              f"{_fmt(m.get('min_d_bf_per_leg')):>7}  {_fmt(m.get('min_d_bp_per_leg')):>7}")
    return 0
