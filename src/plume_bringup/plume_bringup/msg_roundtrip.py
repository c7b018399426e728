"""Cross-process round trip of every custom message in plume_msgs.

``python -m plume_bringup.msg_roundtrip publish`` starts a node that publishes one instance of
every ``plume_msgs/msg`` type, each field set to a distinctive deterministic value, on
``roundtrip/<Type>`` (reliable, transient local, so a late subscriber still gets it) and serves
``roundtrip/set_mode``. ``receive`` starts a node in another process that rebuilds the same
expected instances, waits for each with a timeout and prints one line per type. Used by the
workspace test and, until the missions exist, by ``make demo``.
"""

from __future__ import annotations

import argparse
import array
import sys
from typing import Any, Dict, List

import builtin_interfaces.msg
import plume_msgs.msg
import plume_msgs.srv
import rclpy
from plume_common.qos import LATCHED_QOS
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def custom_message_types() -> List[type]:
    """Return every message class generated for plume_msgs, sorted by name."""
    classes = []
    for name in sorted(dir(plume_msgs.msg)):
        obj = getattr(plume_msgs.msg, name)
        if isinstance(obj, type) and hasattr(obj, 'get_fields_and_field_types'):
            classes.append(obj)
    return classes


def _resolve(type_name: str) -> type:
    package, name = type_name.split('/')
    module = __import__(f'{package}.msg', fromlist=[name])
    return getattr(module, name)


def _scalar(kind: str, seed: int) -> Any:
    if kind == 'boolean':
        return True                        # the default is False, so True is distinctive
    if kind in ('float32', 'float64', 'double', 'float'):
        return 0.25 * seed + 1.5          # exactly representable in float32 and float64
    if kind.startswith('int') or kind.startswith('uint') or kind in ('byte', 'octet'):
        limit = 250 if kind in ('uint8', 'int8', 'byte', 'octet') else 60000
        if kind == 'int8':
            limit = 120
        return (seed * 7 + 3) % limit
    if kind == 'string':
        return f'v{seed}-ü'
    raise ValueError(f'unsupported scalar field type {kind!r}')


def distinctive_instance(msg_class: type, seed: int = 1) -> Any:
    """Build an instance of ``msg_class`` with every field set to a distinctive value.

    Parameters
    ----------
    msg_class : type
        A generated rclpy message class.
    seed : int
        Base of the deterministic values; nested fields and sequence items use derived seeds.
    """
    msg = msg_class()
    for index, (field, kind) in enumerate(msg_class.get_fields_and_field_types().items()):
        value_seed = seed * 31 + index
        if kind.startswith('sequence<'):
            inner = kind[len('sequence<'):-1].split(',')[0]
            items = [_value(inner, value_seed + k) for k in range(3)]
            if inner in ('uint8', 'octet', 'byte'):
                items = array.array('B', items) if inner == 'uint8' else bytes(items)
            elif inner in ('uint16',):
                items = array.array('H', items)
            elif inner in ('float64',):
                items = array.array('d', items)
            setattr(msg, field, items)
        else:
            setattr(msg, field, _value(kind, value_seed))
    return msg


def _value(kind: str, seed: int) -> Any:
    if '/' in kind:
        if kind == 'builtin_interfaces/Time':
            return builtin_interfaces.msg.Time(sec=1000 + seed, nanosec=1000 * seed + 7)
        return distinctive_instance(_resolve(kind), seed)
    return _scalar(kind, seed)


class RoundTripPublisher(Node):
    """Publishes the distinctive instance of every custom message, latched."""

    def __init__(self) -> None:
        super().__init__('roundtrip_publisher')
        self._roundtrip_publishers = []
        for msg_class in custom_message_types():
            pub = self.create_publisher(msg_class, f'roundtrip/{msg_class.__name__}', LATCHED_QOS)
            pub.publish(distinctive_instance(msg_class))
            self._roundtrip_publishers.append(pub)
        self.create_service(plume_msgs.srv.SetMode, 'roundtrip/set_mode', self._on_set_mode)
        self.get_logger().info(f'published {len(self._roundtrip_publishers)} message types')

    def _on_set_mode(self, request, response):
        response.success = request.mode == plume_msgs.msg.TracerStatus.MODE_WINDLESS
        response.message = f'mode {request.mode} received'
        return response


class RoundTripReceiver(Node):
    """Subscribes to every round-trip topic and records what arrives."""

    def __init__(self) -> None:
        super().__init__('roundtrip_receiver')
        self.received: Dict[str, Any] = {}
        self.expected = {c.__name__: distinctive_instance(c) for c in custom_message_types()}
        for msg_class in custom_message_types():
            self.create_subscription(
                msg_class, f'roundtrip/{msg_class.__name__}',
                lambda msg, name=msg_class.__name__: self.received.setdefault(name, msg),
                LATCHED_QOS)
        self.client = self.create_client(plume_msgs.srv.SetMode, 'roundtrip/set_mode')

    def intact(self) -> Dict[str, bool]:
        """Return, per type received so far, whether it equals the expected instance."""
        return {name: msg == self.expected[name] for name, msg in self.received.items()}


def receive(timeout: float) -> int:
    """Run the receiving side; print one line per type; return 0 when all arrived intact."""
    import time
    node = RoundTripReceiver()
    deadline = time.monotonic() + timeout
    try:
        while len(node.received) < len(node.expected) and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        service_ok = False
        if node.client.wait_for_service(timeout_sec=max(0.1, deadline - time.monotonic())):
            request = plume_msgs.srv.SetMode.Request(
                mode=plume_msgs.msg.TracerStatus.MODE_WINDLESS)
            future = node.client.call_async(request)
            remaining = max(0.1, deadline - time.monotonic())
            rclpy.spin_until_future_complete(node, future, timeout_sec=remaining)
            service_ok = future.done() and future.result().success
        status = node.intact()
        for name in sorted(node.expected):
            state = 'intact' if status.get(name) else ('CORRUPT' if name in status else 'MISSING')
            print(f'roundtrip {name}: {state}')
        print(f'roundtrip service SetMode: {"ok" if service_ok else "FAILED"}')
        good = sum(status.values())
        print(f'result: {good}/{len(node.expected)} custom message types intact across processes')
        return 0 if good == len(node.expected) and service_ok else 1
    finally:
        node.destroy_node()


def main(argv=None) -> int:
    """Entry point: ``publish`` or ``receive [--timeout S]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('role', choices=['publish', 'receive'])
    parser.add_argument('--timeout', type=float, default=30.0, help='s, receive deadline')
    args, ros_args = parser.parse_known_args(argv)
    rclpy.init(args=ros_args)
    try:
        if args.role == 'receive':
            return receive(args.timeout)
        node = RoundTripPublisher()
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
        return 0
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
