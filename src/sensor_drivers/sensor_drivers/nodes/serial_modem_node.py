"""Tritech Micron data modem over RS-232 (9600 baud): ranging, 4-byte blocks, master/slave.

Subscribes ``modem/tx`` (plume_msgs/AcousticFrame): on the master (follower) a
``KIND_RANGE_REQUEST`` writes the 4-byte request block and the ``rng`` command; on the slave
(leader) a ``KIND_RANGE_REPLY`` arms the reply block sent automatically when a request arrives
(``auto_reply``) or is written at once; ``KIND_DATA`` is written as blocks (256-byte buffer
budget enforced). Publishes ``modem/rx`` (every received block), ``modem/range``
(plume_msgs/AcousticRange) and ``/diagnostics``. Protocol details: PROTOCOLS.md.

A ``modem/tx`` frame of unknown kind, with more than 256 payload bytes or an over-long
destination is dropped and counted (``rejected_<reason>``); received blocks are stamped with
their receive time (node clock) and the block stream resynchronises after stray bytes
(``parser_stray_bytes``, ``parser_resyncs``).
"""

from __future__ import annotations

from typing import Any, List, Optional
from plume_msgs.msg import AcousticFrame, AcousticRange

from sensor_drivers.core.modem import (frame_problem, KIND_DATA, KIND_RANGE_REPLY,
                                       KIND_RANGE_REQUEST, MicronModemCore)
from sensor_drivers.nodes.common import run_node, RELIABLE_QOS, SerialDriverNode
from sensor_drivers.nodes.modem_common import range_message, rx_message


class SerialModemNode(SerialDriverNode):
    """Serial Micron modem driver.

    Parameters: ``role`` (master/slave), ``peer_id`` (name of the vehicle at the other end,
    used as source of received blocks on the master when a request names none),
    ``sound_speed`` (m/s, informative: the modem converts), ``reply_wait`` (s),
    ``range_timeout`` (s), ``auto_reply`` (bool), ``send_mode_command`` (bool: write
    ``%MS``/``%SL`` on connect), ``block_check`` (bool: resynchronise received blocks on
    their CRC-4).
    """

    sensor_key = 'modem'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('modem_driver', **kwargs)

    def configure(self) -> None:
        """Read the modem parameters (declared from SERIAL_DEVICE_PARAMETERS)."""
        self.core = MicronModemCore(
            role=self.get_parameter('role').value,
            reply_wait=float(self.get_parameter('reply_wait').value),
            range_timeout=float(self.get_parameter('range_timeout').value),
            auto_reply=bool(self.get_parameter('auto_reply').value),
            block_check=bool(self.get_parameter('block_check').value))
        self._parser = self.core.parser
        self.peer = self.get_parameter('peer_id').value
        self.last_request_destination = self.peer
        self.rx_pub = self.create_publisher(AcousticFrame, 'modem/rx', RELIABLE_QOS)
        self.range_pub = self.create_publisher(AcousticRange, 'modem/range', RELIABLE_QOS)
        self.create_subscription(AcousticFrame, 'modem/tx', self.guarded(self._on_tx),
                                 RELIABLE_QOS)
        self.create_timer(0.1, self.guarded(self._poll))
        self.diagnostics_counters = self.core.counters

    def on_connect(self) -> bytes:
        """Optionally set the modem role."""
        if bool(self.get_parameter('send_mode_command').value):
            return self.core.mode_command()
        return b''

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_tx(self, msg: AcousticFrame) -> None:
        t = self._now()
        payload = bytes(msg.payload)
        if not self.rejects.check(frame_problem(msg.kind, payload, msg.destination_id)):
            return
        if msg.kind == KIND_RANGE_REQUEST and self.core.role == 'master':
            self.last_request_destination = msg.destination_id or self.peer
            self.send(self.core.request_range(payload, self.last_request_destination, t) or b'')
        elif msg.kind == KIND_RANGE_REPLY and self.core.role == 'slave':
            self.core.arm_reply(payload)
            if not self.core.auto_reply:
                self.send(self.core.send_data(payload, t) or b'')
        elif msg.kind == KIND_DATA or msg.kind in (KIND_RANGE_REQUEST, KIND_RANGE_REPLY):
            self.send(self.core.send_data(payload, t) or b'')

    def on_bytes(self, data: bytes, t: float) -> None:
        """Parse modem output received at ``t``; publish receptions, ranges; auto-reply."""
        events, to_write = self.core.on_bytes(data, t)
        self.send(to_write)
        self._handle(events)

    def _poll(self) -> None:
        self._handle(self.core.poll(self._now()))

    def _handle(self, events) -> None:
        for event in events:
            if event.kind == 'rx':
                if self.core.role == 'slave':
                    source, destination, kind = self.peer, self.robot_id, KIND_RANGE_REQUEST
                else:
                    source, destination, kind = self.last_request_destination, \
                        self.robot_id, KIND_DATA
                self.rx_pub.publish(rx_message(event.payload, event.t, source, destination,
                                               kind))
                self.record_received(event.t)
            elif event.kind == 'range':
                self.range_pub.publish(range_message(
                    event, self.robot_id, float(self.get_parameter('sound_speed').value)))
                if event.payload:
                    self.rx_pub.publish(rx_message(event.payload, event.t, event.text,
                                                   self.robot_id, KIND_RANGE_REPLY))
                self.record_received(event.t)


def main(args: Optional[List[str]] = None) -> None:
    """Run the driver."""
    run_node(SerialModemNode, args)


if __name__ == '__main__':
    main()
