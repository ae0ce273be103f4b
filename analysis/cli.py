"""`i3sa analyze PATH... --robot CONFIG [--model FILE] [--json] [--out DIR]`: per-trial and per-level results.

Recordings from the recorder carry their level and outcome (the final `outcome` event on /i3sa/events, then the
bag's custom data); CSV folders of an i3sa export carry theirs in the export's index.yaml; other CSV folders
given in one call form one level (`--ratio` names it). `--outcome PATH=OUTCOME` states a trial's outcome and wins
over the recording's. A recording without one gets a detected outcome (fall, success at rest after complete
cycles, else unknown), marked as detected; only successes are pooled into Table II, and a level's fall trial is
its own entry, up to its tipping point. Warnings (unknown outcomes, outcomes the fall detector contradicts) and
notes (the conductor's lag) go to stderr. A recording that cannot be analysed is refused and the others are
analysed all the same: `i3sa analyze: refused: PATH: why` on stderr. Recordings are checked for physics as well as
shape (`analysis.plausibility`: units, swapped feet, a clock offset, frozen streams, another robot's config or
model, a success cut short), each finding a refusal or a warning named `check: ...`. Exit status: 0 when every recording was
analysed, 1 when some were refused (the others are reported), 2 when none was (bad input, or every recording
refused). `--json` prints one object with `trials`, `levels`, `refused` (`source`, `reason`) and `warnings`;
`--out` writes EUROBENCH PI YAML files and the normalised curves (`analysis.pi_export`). A progress bar goes to
stderr when it is a terminal.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from analysis.names import TABLE2_KEYS, TABLE2_LABELS, paper_unit
from analysis.outcomes import STATED
from analysis.progress import Progress

if TYPE_CHECKING:
    from analysis.refusals import Refusal
    from analysis.results import FallCycle, LevelResult, TrialResult

HELP = "analyse recordings (bags or EUROBENCH CSV folders) with the I3SA indicators"
MAX_RATE_HZ = 10_000.0
MAX_THRESHOLD_N = 10_000.0


def _bounded(name: str, low: float, high: float, *, low_open: bool = True,
             allow_zero: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number in (low, high] (or [low, high]), 0 too when `allow_zero`."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if allow_zero and value == 0:
            return value
        above = value > low if low_open else value >= low
        if not (math.isfinite(value) and above and value <= high):
            bracket = "(" if low_open else "["
            extra = " or 0" if allow_zero else ""
            raise argparse.ArgumentTypeError(f"expected {name} in {bracket}{low:g}, {high:g}]{extra}, got {text}")
        return value
    return parse


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of processes, got {text!r}") from None
    if not 1 <= value <= 256:
        raise argparse.ArgumentTypeError(f"expected 1..256 processes, got {value}")
    return value


def description() -> str:
    """The command's description: the second paragraph of this module's docstring."""
    return __doc__.split("\n\n")[1] if __doc__ else ""


def add_arguments(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """The arguments of `analyze` (PATH... and --robot optional when not `required`: another mode exists)."""
    parser.add_argument("paths", nargs="+" if required else "*", metavar="PATH",
                        help="rosbag2 directory, .mcap/.db3/.bag file or CSV trial folder")
    parser.add_argument("--robot", required=required, metavar="CONFIG", help="robot config name or YAML path")
    parser.add_argument("--model", metavar="FILE", help="model file (URDF or RBDL Lua) overriding the config's")
    parser.add_argument("--json", action="store_true", help="print one JSON object with `trials` and `levels`")
    parser.add_argument("--out", metavar="DIR", help="write EUROBENCH PI YAML files and curves CSV here")
    parser.add_argument("--ratio", type=_bounded("a step-length ratio", 0.0, 2.0),
                        help="level ratio of sources that do not carry one (CSV folders), in (0, 2]")
    parser.add_argument("--rate", type=_bounded("a rate in Hz", 1.0, MAX_RATE_HZ, low_open=False, allow_zero=True),
                        default=200.0, help="resample bags to this rate in Hz (default 200, at most 10000; "
                        "0 keeps the wrench stamps)")
    parser.add_argument("--recorded-events", action="store_true",
                        help="use the recording's gaitEvents.yaml instead of detecting contacts at 10 N")
    parser.add_argument("--contact-threshold", type=_bounded("a force in N", 0.0, MAX_THRESHOLD_N), default=10.0,
                        metavar="N", help="normal force (N) above which a foot is in contact (default 10, the "
                        "paper's; at most 10000)")
    parser.add_argument("--derive-velocities", action="store_true",
                        help="differentiate the positions instead of using recorded velocities (see AnalysisSettings)")
    parser.add_argument("--cp-variant", choices=("V1", "V2"), default="V2", help="capture point: textbook (V1) or I3SA's (V2)")
    parser.add_argument("--outcome", action="append", default=[], metavar="PATH=OUTCOME",
                        help=f"state a recording's outcome ({'|'.join(STATED)}); overrides the recording's own; "
                             "repeat for several")
    parser.add_argument("--workers", type=_workers, help="parallel processes (default: all usable cores)")


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> argparse.ArgumentParser:
    """Register the `analyze` subcommand."""
    parser = sub.add_parser("analyze", help=HELP, description=description())
    add_arguments(parser)
    parser.set_defaults(func=run)
    return parser


def _num(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(float(value)) else float(value)


def _table2_json(figures: Mapping[str, float | None]) -> dict[str, float | None]:
    return {key: _num(figures.get(key)) for key in TABLE2_KEYS}


def trial_json(result: TrialResult) -> dict[str, object]:
    """The JSON form of a `TrialResult`."""
    return {
        "source": result.source,
        "outcome": result.outcome,
        "outcome_source": result.outcome_source,
        "detected": result.outcome_detected,
        "detected_outcome": result.detected_outcome,
        "pooled": result.outcome == "success",
        "ratio": _num(result.ratio),
        "step_length": _num(result.step_length),
        "duration": result.duration,
        "events": result.gait_events.as_dict(),
        "cycles": result.cycles,
        "cycle_times": [list(c) for c in result.cycle_times],
        "per_cycle": {key: [_num(row[key]) for row in result.table2] for key in TABLE2_KEYS},
        "tipping_time": _num(result.tipping_time),
        "fall_detector": result.fall_detail,
        "warnings": list(result.warnings),
        "notes": list(result.notes),
    }


def fall_json(cycle: FallCycle | None) -> dict[str, object] | None:
    """The JSON form of a level's `FallCycle`: tipping time and fraction, Table II up to tipping, curves on `s`."""
    if cycle is None:
        return None
    return {
        "source": cycle.source,
        "tipping_time": _num(cycle.tipping_time),
        "start_fraction": _num(cycle.start),
        "tipping_fraction": _num(cycle.tipping),
        "aligned_to": cycle.aligned_to,
        "table2_window": cycle.table2_window,
        "table2": _table2_json(cycle.table2),
        "s": [_num(x) for x in cycle.s],
        "curves": {name: [_num(x) for x in values] for name, values in cycle.curves.items()},
    }


def level_json(level: LevelResult) -> dict[str, object]:
    """The JSON form of a `LevelResult` (Table II in SI units: m, m/s, 1/s)."""
    return {
        "ratio": _num(level.ratio),
        "step_length": _num(level.step_length),
        "cycles": level.cycles,
        "trials": list(level.trials),
        "excluded": list(level.excluded),
        "table2": {key: {"mean": _num(v["mean"]), "sd": _num(v["sd"]), "n": v["n"]} for key, v in level.table2.items()},
        "fall": fall_json(level.fall_cycle),
        "warnings": list(level.warnings),
    }


def _cells(figures: Mapping[str, float | None], spread: Mapping[str, float] | None = None) -> list[str]:
    """Table II cells in the paper's units: `mean ± sd` (or the value alone)."""
    cells = []
    for key in TABLE2_KEYS:
        _unit, scale, digits = paper_unit(key)
        m = figures.get(key, float("nan"))
        s = spread.get(key, float("nan")) if spread else float("nan")
        m = float("nan") if m is None else m
        cells.append("-" if not math.isfinite(m) else f"{m * scale:.{digits}f} ± {s * scale:.{digits}f}"
                     if math.isfinite(s) else f"{m * scale:.{digits}f}")
    return cells


def text_report(trials: Sequence[TrialResult], levels: Sequence[LevelResult], refused: Sequence[Refusal] = ()) -> str:
    """A human-readable summary in the paper's units (cm, cm/s, 1/s); the fall trial is its level's own row, a
    refused recording (`analysis.refusals.Refusal`) one line saying so (its reason is on stderr)."""
    lines = [f"{r.source}: refused, not analysed" for r in refused]
    for r in trials:
        how = f"{r.outcome} (detected)" if r.outcome_detected else r.outcome
        lines.append(f"{r.source}: {how}, {r.duration:.1f} s, {r.cycles} cycles"
                     + (f", tipping at {r.tipping_time:.2f} s" if r.tipping_time is not None else "")
                     + ("" if r.outcome == "success" else ", not pooled"))
    header = ["step", "cycles"] + [f"{TABLE2_LABELS[k]} [{paper_unit(k)[0]}]" for k in TABLE2_KEYS]
    lines.append("")
    lines.append(" | ".join(header))
    for lv in levels:
        step = "?" if lv.step_length is None else f"{lv.step_length * 100:.2f} cm"
        means = {k: v["mean"] for k, v in lv.table2.items()}
        sds = {k: v["sd"] for k, v in lv.table2.items()}
        lines.append(" | ".join([step, str(lv.cycles), *_cells(means, sds)]))
        if lv.fall_cycle is not None:
            fall = lv.fall_cycle
            lines.append(" | ".join([f"{step} fall", f"tipping at {fall.tipping_time:.2f} s (s = {fall.tipping:.2f})",
                                     *_cells(fall.table2)]))
    return "\n".join(lines)


def all_warnings(levels: Sequence[LevelResult]) -> list[str]:
    """Every level's warnings, in level order."""
    return [w for lv in levels for w in lv.warnings]


def parse_outcomes(items: Sequence[str]) -> dict[str, str]:
    """`PATH=OUTCOME` items -> {path: outcome}; raises ValueError naming a malformed item."""
    out = {}
    for item in items:
        path, sep, outcome = item.rpartition("=")
        outcome = outcome.strip().lower()
        if not sep or not path or outcome not in STATED:
            raise ValueError(f"--outcome {item!r}: expected PATH=OUTCOME with OUTCOME one of {', '.join(STATED)}")
        out[path] = outcome
    return out


def run(args: argparse.Namespace) -> int:
    """Handle `i3sa analyze PATH...`: exit status 0 all analysed, 1 some refused, 2 none (module docstring)."""
    from analysis.model import ModelError
    from analysis.pi_export import export
    from analysis.pipeline import AnalysisSettings, TrialFacts, analyze_recordings, same_recording, stated_for
    from analysis.preprocess import PreprocessError
    from analysis.sources.errors import SourceError
    from analysis.writable import unwritable_reason, write_failed
    from robot_config import find_config

    paths = list(getattr(args, "paths", None) or [])
    if not paths or not getattr(args, "robot", None):
        print("i3sa analyze: give PATH... and --robot CONFIG", file=sys.stderr)
        return 2
    missing = [p for p in paths if not Path(p).exists()]
    if missing:
        print(f"i3sa analyze: no such recording: {', '.join(missing)}", file=sys.stderr)
        return 2
    try:
        outcomes = parse_outcomes(getattr(args, "outcome", None) or [])
    except ValueError as exc:
        print(f"i3sa analyze: {exc}", file=sys.stderr)
        return 2
    unmatched = [p for p in outcomes if not any(same_recording(p, q) for q in paths)]
    if unmatched:
        print(f"i3sa analyze: --outcome names a recording not given: {', '.join(unmatched)}", file=sys.stderr)
        return 2
    unwritable = unwritable_reason(Path(args.out)) if args.out else None
    if unwritable:
        print(f"i3sa analyze: --out {unwritable}", file=sys.stderr)
        return 2
    quiet = bool(getattr(args, "quiet", False))  # `i3sa -q analyze`: errors and refusals only
    settings = AnalysisSettings(rate=args.rate or None, recorded_events=args.recorded_events, cp_variant=args.cp_variant,
                                derive_velocities=args.derive_velocities, threshold=args.contact_threshold,
                                ratio=args.ratio)
    try:
        config_path = find_config(args.robot)
        facts = [TrialFacts(outcome=stated_for(p, outcomes)) for p in paths]
        analysed = analyze_recordings(paths, str(config_path), args.model, settings, workers=args.workers,
                                      progress=Progress(), facts=facts)
    except (SourceError, ModelError, PreprocessError, ValueError, FileNotFoundError) as exc:
        print(f"i3sa analyze: {exc}", file=sys.stderr)
        return 2
    trials, levels = analysed.trials, analysed.levels
    for refused in analysed.refused:
        print(f"i3sa analyze: refused: {refused.reason}", file=sys.stderr)
    for r in () if quiet else trials:
        for warning in r.warnings:
            print(f"i3sa analyze: warning: {r.source}: {warning}", file=sys.stderr)
        for note in r.notes:
            print(f"i3sa analyze: note: {r.source}: {note}", file=sys.stderr)
    if args.out and trials:
        try:
            export(args.out, trials, levels)
        except OSError as exc:
            failed = write_failed(Path(args.out), exc)
            if failed is None:
                raise
            print(f"i3sa analyze: {failed}", file=sys.stderr)
            return 2
    warnings = all_warnings(levels)
    said = {f"{r.source}: {w}" for r in trials for w in r.warnings}  # a level repeats its trials' warnings
    for warning in () if quiet else warnings:
        if warning not in said:
            print(f"i3sa analyze: warning: {warning}", file=sys.stderr)
    if args.json:
        print(json.dumps({"trials": [trial_json(r) for r in trials], "levels": [level_json(lv) for lv in levels],
                          "refused": [{"source": r.source, "reason": r.reason} for r in analysed.refused],
                          "warnings": warnings}))
    elif trials:
        print(text_report(trials, levels, analysed.refused))
        if args.out:
            print(f"\nEUROBENCH files written to {args.out}")
    if not trials:
        return 2
    return 1 if analysed.refused else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run `analyze` on its own (without the `i3sa` dispatcher)."""
    parser = argparse.ArgumentParser(prog="i3sa")
    add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["analyze", *(argv or [])])
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
