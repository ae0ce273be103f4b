"""One walking_controller per ROS domain: before serving, look for another one with a short-lived probe node.

DDS discovery takes a moment, so the probe watches the ROS graph for up to PROBE_TIME seconds; when another
`walking_controller` is there it asks it for its read-only `pid` and `host` parameters to name it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

NODE = "walking_controller"
PROBE_TIME = 3.0
ASK_TIME = 1.0


@dataclass(frozen=True)
class Other:
    """Another walking_controller seen on the domain: its node path and, when it said, pid and host."""

    path: str
    pid: int | None = None
    host: str | None = None

    def describe(self) -> str:
        """`pid N on HOST`, or the node path when it did not say."""
        if self.pid is None:
            return f"node {self.path}"
        return f"pid {self.pid}" + (f" on {self.host}" if self.host else "")


def find_other(context: Context, timeout: float = PROBE_TIME) -> Other | None:
    """Another walking_controller on the context's domain, watched for up to `timeout` s; None if alone."""
    node = Node("i3sa_sim_probe", context=context)
    try:
        deadline = time.monotonic() + timeout
        while True:
            for name, ns in node.get_node_names_and_namespaces():
                if name == NODE:
                    return _ask(context, node, ns.rstrip("/") + "/" + NODE)
            if time.monotonic() >= deadline:
                return None
            time.sleep(0.1)
    finally:
        node.destroy_node()


def _ask(context: Context, node: Node, path: str) -> Other:
    """The other controller's pid/host parameters, if it answers within ASK_TIME."""
    from rcl_interfaces.srv import GetParameters

    client = node.create_client(GetParameters, path + "/get_parameters")
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        if not client.wait_for_service(timeout_sec=ASK_TIME):
            return Other(path)
        future = client.call_async(GetParameters.Request(names=["pid", "host"]))
        executor.spin_until_future_complete(future, timeout_sec=ASK_TIME)
        values = future.result().values if future.done() and future.result() is not None else []
        if len(values) == 2 and values[0].type == 2:
            return Other(path, int(values[0].integer_value), values[1].string_value or None)
        return Other(path)
    finally:
        executor.remove_node(node)
        executor.shutdown()
        node.destroy_client(client)
