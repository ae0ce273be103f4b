"""`run_i3sa`: the EUROBENCH reference PI's command line, both of its call forms, writing its 106 PI files.

    run_i3sa ROBOT_YAML MODEL POS VEL ACC TRQ FTL FTR GAIT_EVENTS OUT
    run_i3sa --conf ROBOT_YAML --model MODEL --pos POS [--vel VEL] [--acc ACC] [--trq TRQ] [--ftl FTL] [--ftr FTR]
             --gait GAIT_EVENTS --out OUT

The first is the protocol's `input_command` with the output folder appended (the PI manager's call), the second
eb_hum_bench's `run_i3sa.py` (its test plan's Docker call). A first argument `run_i3sa` or `run_i3sa.py` is
dropped, so that `docker run IMAGE run_i3sa.py --conf …` reaches this entry point unchanged. MODEL is an RBDL Lua
model or a URDF. A family whose optional file is not given is skipped with a note on stderr. Bad input: one line
`run_i3sa: message` on stderr, exit status 2, and nothing written.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from i3sa_errors import I3saError

PROG = "run_i3sa"
PI_NAMES = ("run_i3sa", "run_i3sa.py")
POSITIONAL = ("ROBOT_YAML", "MODEL", "POS", "VEL", "ACC", "TRQ", "FTL", "FTR", "GAIT_EVENTS", "OUT")


USAGE = ("%(prog)s ROBOT_YAML MODEL POS VEL ACC TRQ FTL FTR GAIT_EVENTS OUT\n"
         "       %(prog)s --conf ROBOT_YAML --model MODEL --pos POS [--vel VEL] [--acc ACC] [--trq TRQ] [--ftl FTL]\n"
         "                [--ftr FTR] --gait GAIT_EVENTS --out OUT")


def description() -> str:
    """The command's description: the module docstring from the paragraph after the two call forms."""
    return __doc__[__doc__.index("The first is"):].strip()


def flag_parser() -> argparse.ArgumentParser:
    """The `--conf … --out …` form (eb_hum_bench `environment.parse_args`); its usage names both forms."""
    parser = argparse.ArgumentParser(
        prog=PROG, usage=USAGE, description=description(), formatter_class=argparse.RawDescriptionHelpFormatter)
    required = {"conf": "the robot file (robot.yaml)", "model": "the model (.lua or .urdf)",
                "pos": "positions: time, the six free-flyer columns, the joints", "gait": "gaitEvents.yaml",
                "out": "the folder to write the PI files to (created)"}
    optional = {"vel": "velocities", "acc": "accelerations", "trq": "generalized forces (the free-flyer's are the "
                "residual forces)", "ftl": "left foot wrench", "ftr": "right foot wrench"}
    for name, text in required.items():
        parser.add_argument(f"--{name}", type=Path, required=True, help=text)
    for name, text in optional.items():
        parser.add_argument(f"--{name}", type=Path, help=f"{text} (optional: its PIs are skipped without it)")
    return parser


def parse(argv: Sequence[str]) -> argparse.Namespace:
    """Either call form -> one namespace with conf, model, pos, vel, acc, trq, ftl, ftr, gait, out."""
    args = list(argv)
    if args and args[0] in PI_NAMES:
        args = args[1:]
    if not args or any(a.startswith("-") for a in args):
        return flag_parser().parse_args(args)
    if len(args) != len(POSITIONAL):
        flag_parser().error(f"expected {len(POSITIONAL)} arguments ({' '.join(POSITIONAL)}), got {len(args)}")
    keys = ("conf", "model", "pos", "vel", "acc", "trq", "ftl", "ftr", "gait", "out")
    return argparse.Namespace(**{key: Path(value) for key, value in zip(keys, args, strict=True)})


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `run_i3sa` console script; returns the exit status."""
    args = parse(sys.argv[1:] if argv is None else argv)
    from analysis.eurobench_pi.run import run_i3sa
    from analysis.eurobench_pi.run_inputs import RunFiles
    from analysis.sources.csv_folder import TrialFiles

    run = TrialFiles(pos=args.pos, vel=args.vel, acc=args.acc, trq=args.trq, ftl=args.ftl, ftr=args.ftr,
                     gait_events=args.gait)
    files = RunFiles(conf=args.conf, model=args.model, run=run)
    try:
        written, skipped = run_i3sa(files, args.out)
    except I3saError as exc:
        print(f"{PROG}: {exc}", file=sys.stderr)
        return 2
    for note in skipped:
        print(f"{PROG}: skipped {note}", file=sys.stderr)
    print(f"{PROG}: wrote {len(written)} PI files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
