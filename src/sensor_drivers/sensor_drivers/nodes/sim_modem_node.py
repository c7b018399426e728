"""Simulated Tritech Micron modem: frames through the world's acoustic medium.

Subscribes ``modem/tx`` (plume_msgs/AcousticFrame from the follower/leader) and forwards each
frame to ``/world/acoustic_tx`` with ``source_id`` = this vehicle and ``send_stamp`` = now.
Subscribes ``/world/acoustic_rx``; frames received by this vehicle (``header.frame_id`` is
the receiving vehicle, optionally ``<id>/...``; frames without one are taken as heard by
everyone but their source) are published on ``modem/rx``, and the reply to this vehicle's own
pending ranging request also as ``modem/range`` (plume_msgs/AcousticRange) with the range
from the world's timestamps (see ``SimModemCore``). A ``KIND_RANGE_REPLY`` on ``modem/tx``
arms the transponder reply payload (the world sends it automatically).

Inputs: a ``modem/tx`` frame of unknown kind, over 256 payload bytes or with an over-long
destination, and a world frame whose stamps are not finite or lie more than 1 s in the future
of the node clock, are dropped and counted by reason (``rejected_<reason>``); no callback lets
an exception escape.
"""

from __future__ import annotations

import dataclasses
from typing import Any, List, Optional
from plume_common.diagnostics import guarded, reject_task
from plume_common.guards import finite, RejectCounter, stamp_problem
from plume_msgs.msg import AcousticFrame, AcousticRange
from rclpy.node import Node

from sensor_drivers.core.modem import frame_problem
from sensor_drivers.core.parameters import SIM_MODEM_NODE_PARAMETERS
from sensor_drivers.core.rigs import DRIVER_NODE_NAMES, make_modem, ModemRigParams, ros_default
from sensor_drivers.nodes.common import (run_node, ACOUSTIC_QOS, OK, RELIABLE_QOS, Diagnostics,
                                         robot_id_of, sec_to_stamp, stamp_to_sec)
from sensor_drivers.nodes.modem_common import range_message, rx_message


class SimModemNode(Node):
    """Simulated modem.

    Parameters: ``robot_id``, ``diagnostic_period`` (s) and the fields of
    ``ModemRigParams``: ``role`` (master/slave, informative), ``sound_speed`` (m/s),
    ``reply_latency`` (s), ``frame_duration`` (s), ``bit_rate`` (bit/s, 0 = no payload air
    time; must match the world's acoustic settings), ``range_timeout`` (s).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(DRIVER_NODE_NAMES['modem'], **kwargs)
        for name, default in SIM_MODEM_NODE_PARAMETERS.items():  # robot_id, diagnostic_period
            self.declare_parameter(name, default)
        fields = dataclasses.fields(ModemRigParams)
        for field in fields:
            self.declare_parameter(field.name, ros_default(field.default))
        self.robot_id = robot_id_of(self)
        self.core = make_modem(self.robot_id,
                               {f.name: self.get_parameter(f.name).value for f in fields})
        self.world_tx = self.create_publisher(AcousticFrame, '/world/acoustic_tx', ACOUSTIC_QOS)
        self.rx_pub = self.create_publisher(AcousticFrame, 'modem/rx', RELIABLE_QOS)
        self.range_pub = self.create_publisher(AcousticRange, 'modem/range', RELIABLE_QOS)
        self.rejects = RejectCounter()
        self.create_subscription(AcousticFrame, 'modem/tx',
                                 guarded(self, self.rejects, self._on_tx), RELIABLE_QOS)
        self.create_subscription(AcousticFrame, '/world/acoustic_rx',
                                 guarded(self, self.rejects, self._on_world_rx), ACOUSTIC_QOS)
        self.create_timer(0.5, guarded(self, self.rejects, self._poll))
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/modem_driver', 'sim',
                                       float(self.get_parameter('diagnostic_period').value))
        self.diagnostics.add(lambda: (OK, 'simulated', dict(self.core.counters)))
        self.diagnostics.add(reject_task(self.rejects, label='frames'))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_tx(self, msg: AcousticFrame) -> None:
        t = self._now()
        if not self.rejects.check(frame_problem(msg.kind, bytes(msg.payload),
                                                msg.destination_id)):
            return
        frame = self.core.transmit(msg.destination_id, msg.kind, bytes(msg.payload), t)
        out = AcousticFrame()
        out.header.stamp = sec_to_stamp(t)
        out.header.frame_id = f'{self.robot_id}/modem'     # the sending modem
        out.source_id, out.destination_id = frame['source_id'], frame['destination_id']
        out.kind, out.payload = frame['kind'], list(frame['payload'])
        out.send_stamp = sec_to_stamp(t)
        self.world_tx.publish(out)

    def _on_world_rx(self, msg: AcousticFrame) -> None:
        receiver = msg.header.frame_id.split('/')[0] if msg.header.frame_id else ''
        if msg.source_id == self.robot_id or (receiver and receiver != self.robot_id):
            return
        sent, received = stamp_to_sec(msg.send_stamp), stamp_to_sec(msg.receive_stamp)
        problem = frame_problem(msg.kind, bytes(msg.payload))
        if problem is None and not finite(sent, received):
            problem = 'stamp_not_finite'
        if problem is None:
            problem = stamp_problem(received, self._now(), future_tolerance=1.0)
        if not self.rejects.check(problem):
            return
        frame = {'source_id': msg.source_id, 'destination_id': msg.destination_id,
                 'kind': msg.kind, 'payload': bytes(msg.payload),
                 'send_stamp': stamp_to_sec(msg.send_stamp),
                 'receive_stamp': stamp_to_sec(msg.receive_stamp), 'receiver_id': self.robot_id}
        for event in self.core.receive(frame):
            if event.kind == 'rx':
                self.rx_pub.publish(rx_message(event.payload, event.t, msg.source_id,
                                               msg.destination_id, msg.kind,
                                               frame['send_stamp']))
            elif event.kind == 'range':
                self.range_pub.publish(range_message(event, self.robot_id,
                                                     self.core.sound_speed))

    def _poll(self) -> None:
        self.core.poll(self._now())


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated modem driver."""
    run_node(SimModemNode, args)


if __name__ == '__main__':
    main()
