"""The optional parts of i3sa (the `ros` extra) and the one-line message when a command needs a missing one."""

from __future__ import annotations

import sys

ROS_HINT = "install i3sa[ros] or source /opt/ros/jazzy"


def missing_ros(command: str) -> str | None:
    """None when rclpy imports; else the message that `i3sa COMMAND` needs ROS 2 and how to get it."""
    try:
        import rclpy  # noqa: F401 - only checking that ROS 2 is there
    except ImportError:
        return f"i3sa {command} needs ROS 2: {ROS_HINT}"
    return None


def require_ros(command: str) -> bool:
    """Print the missing-ROS line on stderr and return False when rclpy is missing (the caller exits 2)."""
    message = missing_ros(command)
    if message:
        print(message, file=sys.stderr)
    return message is None
