"""Host one robot's nodes in one process and one executor.

``python -m plume_bringup.robot_host --nodes mod_a,mod_b --ros-args -r __ns:=/k1 ...``
imports each module, finds the ``rclpy.node.Node`` subclass it defines (or the class named
after a colon, ``mod:Class``) and instantiates it with no arguments. The ROS arguments are
global to the process, so the namespace, ``use_sim_time`` and parameter files apply to every
node, exactly as if each had been started alone.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import signal
import sys
from typing import List

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


def node_class(spec: str) -> type:
    """Return the Node subclass named by ``module`` or ``module:Class``."""
    module_name, _, class_name = spec.partition(':')
    module = importlib.import_module(module_name)
    if class_name:
        return getattr(module, class_name)
    candidates = [obj for _, obj in inspect.getmembers(module, inspect.isclass)
                  if issubclass(obj, Node) and obj is not Node and obj.__module__ == module_name]
    if len(candidates) != 1:
        raise RuntimeError(f'{module_name}: expected exactly one Node subclass, found '
                           f'{[c.__name__ for c in candidates]}; name one as {module_name}:Class')
    return candidates[0]


def main(argv: List[str] = None) -> int:
    """Start the named nodes and spin them until SIGINT/SIGTERM."""
    argv = sys.argv[1:] if argv is None else argv
    split = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--nodes', required=True, help='comma-separated node modules')
    args = parser.parse_args(argv[:split])
    classes = [node_class(spec) for spec in args.nodes.split(',') if spec]
    # Own signal handling: SIGINT/SIGTERM only set a flag, the executor finishes the callback
    # it is in, then the nodes are destroyed and the context shut down in order. (With
    # rclpy's handlers the context can vanish under a take or publish in progress.)
    rclpy.init(args=[sys.argv[0], *argv[split:]], signal_handler_options=SignalHandlerOptions.NO)
    stop = {'requested': False}

    def request_stop(signum, frame):
        stop['requested'] = True

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, request_stop)
    executor = SingleThreadedExecutor()
    nodes = []
    try:
        for cls in classes:
            node = cls()
            nodes.append(node)
            executor.add_node(node)
        while not stop['requested'] and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in reversed(nodes):
            close = getattr(node, 'close', None)
            if callable(close):
                close()
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
