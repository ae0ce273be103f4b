"""Reader for an eb_hum_bench / EUROBENCH trial folder: `pos/vel/acc/trq/ftl/ftr.csv` (`;`-separated).

`pos.csv` (required) holds `time`, the RBDL base coordinates `base_link_tx..rx` and one column per joint;
`vel/acc/trq.csv` (optional) their derivatives and generalized forces; `ftl/ftr.csv` (required) the foot
wrenches `force_x..torque_z`. Files may also carry the EUROBENCH prefix (`cond_1_run_2_pos.csv`). The base
is converted to a Pinocchio free-flyer (indicators.md §1), joints are picked by name into the model's order
(a `_link` column stands for the `_joint` of the same name, as in eb_hum_bench). All files are put on the
`pos.csv` time base: rows are taken as they are when the files have the same length and their stamps agree
to a quarter sample (the reference's logger writes one row per cycle in every file), otherwise linearly
interpolated. Every file must span the same time as `pos.csv` (`analysis.recording_checks`: within 0.25 s, a
time column in milliseconds is named as such) or the folder is refused naming both files; gaps in a file's time
column become `TrialData.gaps` and warnings. A `gaitEvents.yaml` next to the files is read into
`TrialData.gait_events`; a folder of an i3sa export gets its run's outcome and level from the export's
`index.yaml` (`analysis.sources.export_index`). `read_trial_files` reads the same files named one by one, wherever
they are (the reference PI's call, `analysis.eurobench_pi`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, overload

import numpy as np

from analysis import base_coordinates as bc
from analysis.recording_checks import StreamTimes, find_gaps, gap_warnings, span_problems
from analysis.sources.errors import SourceError
from analysis.sources.export_index import export_run_meta
from analysis.sources.gait_events_file import read_gait_events
from analysis.trial_data import TrialData, Wrench

WRENCH_COLUMNS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")


@overload
def find_file(folder: Path, kind: str, required: Literal[True] = True) -> Path: ...
@overload
def find_file(folder: Path, kind: str, required: bool) -> Path | None: ...
def find_file(folder: Path, kind: str, required: bool = True) -> Path | None:
    """`<kind>.csv` in `folder`, or the single `*_<kind>.csv` (EUROBENCH prefixed name)."""
    exact = folder / f"{kind}.csv"
    if exact.is_file():
        return exact
    matches = sorted(folder.glob(f"*_{kind}.csv"))
    if len(matches) == 1:
        return matches[0]
    if len(matches) > 1:
        raise SourceError(folder, f"several {kind} files: {', '.join(m.name for m in matches)}")
    if required:
        raise SourceError(folder, f"missing {kind}.csv")
    return None


def read_table(path: Path) -> tuple[list[str], np.ndarray]:
    """Header and (rows, columns) float array of a `;`-separated CSV; checks shape, NaNs and the time column."""
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise SourceError(path, f"cannot read: {exc}") from exc
    lines = [line for line in lines if line.strip()]
    if not lines:
        raise SourceError(path, "empty file")
    header = [name.strip() for name in lines[0].split(";")]
    if "time" not in header:
        raise SourceError(path, "missing column 'time'")
    if len(lines) < 2:
        raise SourceError(path, "no data rows")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        cells = line.split(";")
        if len(cells) != len(header):
            raise SourceError(path, f"line {number} has {len(cells)} fields, the header has {len(header)} (truncated file?)")
        try:
            rows.append([float(c) for c in cells])
        except ValueError as exc:
            raise SourceError(path, f"line {number}: {exc}") from exc
    data = np.asarray(rows, dtype=float)
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:
        row, col = bad[0]
        raise SourceError(path, f"non-finite value in column '{header[col]}' at line {row + 2}")
    t = data[:, header.index("time")]
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        kind = "duplicate" if steps[k] == 0 else "non-monotonic"
        raise SourceError(path, f"{kind} time at line {k + 3} ({t[k + 1]!r} after {t[k]!r})")
    return header, data


def columns(path: Path, header: list[str], data: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """(rows, len(names)) block of the named columns; a `_joint` name falls back to its `_link` twin."""
    index = {name: i for i, name in enumerate(header)}
    picked = []
    for name in names:
        alias = name[: -len("_joint")] + "_link" if name.endswith("_joint") else None
        if name in index:
            picked.append(index[name])
        elif alias in index:
            picked.append(index[alias])
        else:
            raise SourceError(path, f"missing column '{name}'")
    return data[:, picked]


def on_time_base(t: np.ndarray, t_file: np.ndarray, values: np.ndarray) -> np.ndarray:
    """`values` sampled at `t_file`, expressed on `t` (row-aligned if the stamps agree, else interpolated)."""
    if t_file.shape == t.shape:
        dt = float(np.median(np.diff(t))) if t.size > 1 else np.inf
        if np.max(np.abs(t_file - t)) <= 0.25 * dt:
            return values
    return np.column_stack([np.interp(t, t_file, values[:, i]) for i in range(values.shape[1])])


def joint_columns(header: list[str]) -> list[str]:
    """The joint columns of a pos/vel/acc/trq header, in file order."""
    return [name for name in header if name != "time" and name not in bc.BASE_COLUMNS]


@dataclass(frozen=True)
class TrialFiles:
    """The files of one run, each where it is: `pos` required, the others optional (None when not given)."""

    pos: Path
    vel: Path | None = None
    acc: Path | None = None
    trq: Path | None = None
    ftl: Path | None = None
    ftr: Path | None = None
    gait_events: Path | None = None


def folder_files(folder: Path) -> TrialFiles:
    """The files of a trial folder: `pos`, `ftl`, `ftr` required, `vel/acc/trq` and the gait events if present."""
    return TrialFiles(
        pos=find_file(folder, "pos"),
        vel=find_file(folder, "vel", required=False),
        acc=find_file(folder, "acc", required=False),
        trq=find_file(folder, "trq", required=False),
        ftl=find_file(folder, "ftl"),
        ftr=find_file(folder, "ftr"),
        gait_events=find_file_yaml(folder),
    )


def read_csv_folder(folder: str | Path, joint_names: Sequence[str] | None = None) -> TrialData:
    """Read a trial folder into `TrialData`; `joint_names` is the model's joint order (default: pos.csv order)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise SourceError(folder, "not a directory")
    return read_trial_files(folder_files(folder), joint_names, folder, export_run_meta(folder))


def read_trial_files(
    files: TrialFiles, joint_names: Sequence[str] | None = None, source: str | Path | None = None,
    meta: dict[str, str] | None = None,
) -> TrialData:
    """Read the files of one run into `TrialData` (`source` names it in errors; default: pos.csv's folder).

    A run given without `ftl`/`ftr` (the reference PI's call allows it) gets NaN wrenches.
    """
    source = Path(source) if source is not None else files.pos.parent
    pos_path = files.pos
    header, pos = read_table(pos_path)
    t = pos[:, header.index("time")]
    names = tuple(joint_names) if joint_names is not None else tuple(joint_columns(header))
    present = [c for c in bc.BASE_COLUMNS if c in header]
    if present and len(present) != len(bc.BASE_COLUMNS):
        missing = [c for c in bc.BASE_COLUMNS if c not in header]
        raise SourceError(pos_path, f"missing column '{missing[0]}' (base needs all of {', '.join(bc.BASE_COLUMNS)})")
    has_base = bool(present)
    n = t.shape[0]
    reference = StreamTimes(pos_path.name, t)
    gaps = {pos_path.name: find_gaps(t)}

    def on_pos_time(path: Path, t_file: np.ndarray, values: np.ndarray) -> np.ndarray:
        problems = span_problems(reference, [StreamTimes(path.name, t_file)])
        if problems:
            raise SourceError(source, problems[0])
        gaps[path.name] = find_gaps(t_file)
        return on_time_base(t, t_file, values)
    coords = columns(pos_path, header, pos, bc.BASE_COLUMNS) if has_base else np.full((n, 6), np.nan)
    q = np.hstack([bc.base_configuration(coords) if has_base else np.full((n, 7), np.nan),
                   columns(pos_path, header, pos, names)])

    def derivative_file(path: Path | None) -> np.ndarray | None:
        if path is None:
            return None
        h, d = read_table(path)
        return on_pos_time(path, d[:, h.index("time")], columns(path, h, d, (*bc.BASE_COLUMNS, *names)))

    rates = derivative_file(files.vel)
    accels = derivative_file(files.acc)
    forces = derivative_file(files.trq)
    v = a = tau = None
    if rates is not None:
        base_v = bc.base_velocity(coords, rates[:, :6]) if has_base else np.full((n, 6), np.nan)
        v = np.hstack([base_v, rates[:, 6:]])
        if accels is not None:
            base_a = bc.base_acceleration(coords, rates[:, :6], accels[:, :6]) if has_base else np.full((n, 6), np.nan)
            a = np.hstack([base_a, accels[:, 6:]])
    if forces is not None:
        base_f = bc.base_generalized_force(coords, forces[:, :6]) if has_base else np.full((n, 6), np.nan)
        tau = np.hstack([base_f, forces[:, 6:]])

    def wrench(path: Path | None) -> Wrench:
        if path is None:
            return Wrench(force=np.full((n, 3), np.nan), torque=np.full((n, 3), np.nan))
        h, d = read_table(path)
        w = on_pos_time(path, d[:, h.index("time")], columns(path, h, d, WRENCH_COLUMNS))
        return Wrench(force=w[:, :3].copy(), torque=w[:, 3:].copy())

    left, right = wrench(files.ftl), wrench(files.ftr)
    gap_intervals, warnings = gap_warnings(gaps)
    return TrialData(
        source=str(source),
        t=t.copy(),
        joint_names=names,
        q=q,
        v=v,
        a=a,
        tau=tau,
        left=left,
        right=right,
        imu=None,
        has_base_pose=has_base,
        meta={"format": "eurobench_csv", **(meta or {})},
        gait_events=read_gait_events(files.gait_events) if files.gait_events is not None else None,
        gaps=tuple(gap_intervals),
        warnings=tuple(warnings),
        recorded_joints=tuple(joint_columns(header)),
    )


def find_file_yaml(folder: Path) -> Path | None:
    """`gaitEvents.yaml` or a single `*_gaitEvents.yaml` in the folder, if any."""
    exact = folder / "gaitEvents.yaml"
    if exact.is_file():
        return exact
    matches = sorted(folder.glob("*_gaitEvents.yaml"))
    return matches[0] if len(matches) == 1 else None
