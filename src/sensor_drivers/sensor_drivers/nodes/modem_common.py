"""Message conversion shared by the simulated and serial modem drivers."""

from __future__ import annotations

from plume_msgs.msg import AcousticFrame, AcousticRange

from sensor_drivers.core.modem import ModemEvent, decode_reply_fields
from sensor_drivers.nodes.common import sec_to_stamp


def range_message(event: ModemEvent, requester: str, sound_speed: float) -> AcousticRange:
    """Build plume_msgs/AcousticRange from a ``range`` event (reply fields decoded if valid)."""
    msg = AcousticRange()
    msg.header.stamp = sec_to_stamp(event.t)
    msg.header.frame_id = f'{requester}/base_link'
    msg.requester_id, msg.responder_id = requester, event.text
    msg.range = float(event.range)
    msg.sound_speed = float(sound_speed)
    msg.travel_time = msg.range / msg.sound_speed
    msg.round_trip_time = float(event.round_trip_time)
    msg.payload = list(event.payload)
    fields = decode_reply_fields(event.payload) if event.payload else {}
    if fields.get('heading') is not None:
        msg.has_heading, msg.responder_heading = True, float(fields['heading'])
    if fields.get('crosswind_scale') is not None:
        msg.has_crosswind_scale = True
        msg.crosswind_scale = float(fields['crosswind_scale'])
    if fields.get('vertical_scale') is not None:
        msg.has_vertical_scale, msg.vertical_scale = True, float(fields['vertical_scale'])
    return msg


def rx_message(payload: bytes, t: float, source: str, destination: str, kind: int,
               send_stamp: float = 0.0) -> AcousticFrame:
    """Build the plume_msgs/AcousticFrame published on ``modem/rx``."""
    msg = AcousticFrame()
    msg.header.stamp = sec_to_stamp(t)
    msg.source_id, msg.destination_id, msg.kind = source, destination, int(kind)
    msg.payload = list(payload)
    msg.send_stamp = sec_to_stamp(send_stamp)
    msg.receive_stamp = sec_to_stamp(t)
    return msg
