"""Readers that turn a recording (rosbag2, ROS 1 bag, EUROBENCH CSV folder) into `TrialData`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from analysis.sources.errors import SourceError

if TYPE_CHECKING:
    from analysis.sources.bag import BagTopics
    from analysis.trial_data import TrialData

__all__ = ["SourceError", "is_csv_folder", "read_source"]


def is_csv_folder(path: str | Path) -> bool:
    """Whether `path` is an EUROBENCH / eb_hum_bench trial folder (it holds a pos.csv or *_pos.csv)."""
    path = Path(path)
    return path.is_dir() and ((path / "pos.csv").is_file() or any(path.glob("*_pos.csv")))


def read_source(path: str | Path, joint_names: Sequence[str] | None = None, topics: BagTopics | None = None,
                rate: float | None = None) -> TrialData:
    """Read a CSV trial folder or a bag (rosbag2 directory, .mcap, .db3, ROS 1 .bag) into `TrialData`.

    `topics` (a `BagTopics`) and `rate` (Hz, None = the left wrench's stamps) apply to bags only.
    """
    if is_csv_folder(path):
        from analysis.sources.csv_folder import read_csv_folder

        return read_csv_folder(path, joint_names)
    from analysis.sources.bag import read_bag

    return read_bag(path, topics, joint_names, rate)
