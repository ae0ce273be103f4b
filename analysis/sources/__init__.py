"""Readers that turn a recording (rosbag2, ROS 1 bag, EUROBENCH CSV folder) into `TrialData`."""

from analysis.sources.errors import SourceError

__all__ = ["SourceError"]
