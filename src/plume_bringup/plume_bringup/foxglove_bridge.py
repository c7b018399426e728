"""Live bridge: every topic of the graph to Foxglove over its WebSocket protocol.

``plume-launch MISSION --foxglove [PORT]`` starts this node beside the recorder; it can also run
alone (``python -m plume_bringup.foxglove_bridge --ros-args -p port:=8765``). It discovers
topics as the recorder does (:mod:`plume_bringup.topics`), subscribes with raw CDR and
forwards each message unchanged on a ``foxglove-sdk`` channel with ``cdr`` message encoding
and the ``ros2msg`` schema text that the bags embed (rosbags' Jazzy typestore, with
``plume_msgs`` registered). So Foxglove decodes the custom types without a ROS install.
Topics that appear later are added as they are discovered. Throttled topics follow the
recorder's throttle (``throttle_topics``).

Nothing is forwarded while no client subscribes to a channel (``Channel.has_sinks``), so an
idle bridge costs only the subscriptions. The server binds to 127.0.0.1 unless ``host`` says
otherwise, and it has no authentication: put a reverse proxy with TLS in front of it to watch
from another machine (docs/live.md).

Log times are the bridge's ROS clock at reception (sim time under ``use_sim_time``, as in
the bags).
"""

from __future__ import annotations

import sys
from typing import Any, Dict

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from plume_bringup.topics import TopicDiscovery, parse_throttle

BRIDGE_PARAMETERS: Dict[str, Any] = {
    'host': '127.0.0.1',            # address the WebSocket server binds to
    'port': 8765,                   # its port (0: any free port, printed on stderr)
    'discovery_period': 0.5,        # s between topic discoveries
    'throttle_topics': [''],        # 'topic:period_s': at most one message per period
    'server_name': 'plume_tracing',
}


class FoxgloveBridge(Node):
    """Forwards every discovered topic to a Foxglove WebSocket server (see module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('foxglove_bridge', **kwargs)
        import foxglove
        from foxglove import Channel, Context, Schema
        for name, default in BRIDGE_PARAMETERS.items():
            self.declare_parameter(name, default)
        g = self.get_parameter
        self.throttle = parse_throttle(g('throttle_topics').value)
        self._last_sent: Dict[str, int] = {}
        self._channel_class, self._schema_class = Channel, Schema
        self.fox_context = Context()
        self.server = foxglove.start_server(
            name=str(g('server_name').value), host=str(g('host').value),
            port=int(g('port').value), context=self.fox_context, supported_encodings=['cdr'])
        self.port = int(self.server.port)
        self.channels: Dict[str, Any] = {}
        self.forwarded = 0
        self.discovery = TopicDiscovery(self, self._on_message, self._add_topic)
        self.discovery.discover()
        # steady clock: under sim time the world holds /clock until this node has subscribed
        self.create_timer(float(g('discovery_period').value), self.discovery.discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'Foxglove WebSocket server on ws://{g("host").value}:'
                               f'{self.port}')

    def _add_topic(self, topic: str, type_name: str) -> bool:
        try:
            text = self.discovery.schema_text(type_name)
        except Exception as error:  # noqa: BLE001 - an unknown type is reported, not fatal
            self.get_logger().warning(f'not forwarding {topic} ({type_name}): {error}')
            return False
        schema = self._schema_class(name=type_name, encoding='ros2msg', data=text.encode())
        self.channels[topic] = self._channel_class(topic, schema=schema, message_encoding='cdr',
                                                   context=self.fox_context)
        return True

    def _on_message(self, topic: str, data: bytes) -> None:
        channel = self.channels.get(topic)
        if channel is None or not channel.has_sinks():
            return
        now = self.get_clock().now().nanoseconds
        period = self.throttle.get(topic)
        if period is not None:
            if now - self._last_sent.get(topic, -10**18) < period * 1e9:
                return
            self._last_sent[topic] = now
        channel.log(bytes(data), log_time=now)
        self.forwarded += 1

    def close(self) -> None:
        """Stop the WebSocket server (idempotent)."""
        if self.server is not None:
            self.server.stop()
            self.server = None


def main(args=None) -> int:
    """Run the bridge until SIGINT/SIGTERM."""
    from rclpy.executors import ExternalShutdownException
    rclpy.init(args=args)
    node = None
    try:
        node = FoxgloveBridge()
        print(f'[foxglove_bridge] port {node.port}', file=sys.stderr, flush=True)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
