"""`i3sa robots` lists the robot configs; `i3sa robots check FILE` validates one."""

from __future__ import annotations

import argparse
import json


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("robots", help="list the robot configs, or check one",
                            description="List the robot configs found in the config directories "
                            "($I3SA_CONFIG_DIR, then configs/robots/), or validate one file.")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(func=run_list)
    actions = parser.add_subparsers(dest="action", metavar="ACTION")
    check = actions.add_parser("check", help="validate a robot config file and its model (exit status 2 if bad)",
                               description="Validate a robot config: the file (UTF-8 YAML, no duplicate keys), "
                               "every value (types and bounds), and its model (parsed, frames found, leg length "
                               "within 5 % of the model's). Exit status 2 with file:line: key: expectation.")
    check.add_argument("file", help="robot config YAML, or a robot name")
    check.set_defaults(func=run_check)


def run_list(args: argparse.Namespace) -> int:
    """One line (or JSON object) per config found, INVALID for one that does not load."""
    from conductor.text_safety import terminal_safe
    from robot_config import ConfigError, list_configs, load_robot_config

    rows = []
    for path in list_configs():
        try:
            cfg = load_robot_config(path).config
            rows.append({"name": cfg.name, "path": str(path), "leg_length": cfg.leg_length, "mass": cfg.mass,
                         "controller": cfg.controller.kind, "simulated": cfg.sim is not None,
                         "description": cfg.description, "error": None})
        except ConfigError as exc:
            rows.append({"name": path.stem, "path": str(path), "error": str(exc)})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    for row in rows:
        if row["error"]:
            print(f"{row['name']:<14} INVALID  {row['path']}")
        else:
            kind = "sim" if row["simulated"] else "robot"
            print(f"{row['name']:<14} {kind:<5} leg {row['leg_length']:.4f} m  mass {row['mass']:.1f} kg  "
                  f"{row['controller']:<10} {terminal_safe(row['description'])}")
    return 0


def run_check(args: argparse.Namespace) -> int:
    """Validate the file, then its model (parsed, frames found, leg length within 5 %); exit status 2 if bad."""
    from robot_config import load_robot_config

    loaded = load_robot_config(args.file)  # a bad file is refused before Pinocchio is loaded
    from analysis.model_check import check_model

    facts = check_model(loaded)
    cfg = loaded.config
    print(f"{loaded.path}: ok ({cfg.name}, {len(cfg.topics.all())} topics, controller {cfg.controller.kind}, "
          f"model {loaded.model_path.name}: {facts.joints} joints, leg length {facts.leg_length:.4f} m)")
    return 0
