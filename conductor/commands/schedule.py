"""`i3sa schedule --robot NAME` prints the protocol's level table (Table I of the paper) for a robot."""

from __future__ import annotations

import argparse
import json

from robot_config.paths import DEFAULT_ROBOT


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("schedule", help="print the level table (step length, count, time) for a robot",
                            description="Print the I3SA level schedule: percent of leg length, step length, "
                            "step count, step time and distance covered, up to the configured maximum ratio.")
    parser.add_argument("--robot", default=DEFAULT_ROBOT, help="robot name or config file (default %(default)s)")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the level table of `args.robot` (text or JSON)."""
    from conductor.run.protocol import schedule_for
    from robot_config import load_robot_config

    cfg = load_robot_config(args.robot).config
    levels = schedule_for(cfg)
    if args.json:
        print(json.dumps({"robot": cfg.name, "leg_length": cfg.leg_length, "distance": cfg.protocol.distance,
                          "levels": [{"percent": lv.percent, "ratio": lv.ratio,
                                      "step_length_cm": lv.step_length_cm,
                                      "step_length_m": lv.step_length,
                                      "step_count": lv.step_count, "step_time": lv.step_time,
                                      "covered_m": round(lv.covered, 2)} for lv in levels]}, indent=2))
        return 0
    print(f"{cfg.name}: leg length {cfg.leg_length} m, distance {cfg.protocol.distance} m")
    print(f"{'% leg':>5}  {'step length':>11}  {'steps':>5}  {'step time':>9}  {'covered':>7}")
    for lv in levels:
        print(f"{lv.percent:>5}  {lv.step_length_cm:>8.2f} cm  {lv.step_count:>5}  {lv.step_time:>7.2f} s  "
              f"{lv.covered:>5.2f} m")
    return 0
