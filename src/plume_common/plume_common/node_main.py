"""The standard Jazzy ``main`` of a node."""

from __future__ import annotations

from typing import Callable, List, Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def run_node(node_class: Callable[[], Node], args: Optional[List[str]] = None) -> None:
    """Standard Jazzy ``main``: init, spin one node until Ctrl-C or shutdown, clean up.

    A take or publish racing the SIGINT shutdown raises ``RuntimeError`` once rclpy has
    stopped; that is part of stopping and is swallowed, any other error propagates (a bad
    parameter in the constructor exits non-zero with its message).

    Parameters
    ----------
    node_class : callable
        Builds the node (called with no arguments after ``rclpy.init``).
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (ROS arguments included).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
