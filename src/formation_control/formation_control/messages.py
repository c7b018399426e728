"""Conversions between the core's records and plume_msgs (the nodes' only message code).

:class:`~formation_control.core.records.Share` <-> ``plume_msgs/FormationShare`` and
:class:`~formation_control.core.records.Status` -> ``plume_msgs/TracerStatus``, field by field
(the records have exactly the messages' fields). Used by the tracer and the baseline nodes.
"""

from __future__ import annotations

from plume_msgs.msg import FormationShare, TracerStatus

from formation_control.core.records import Share, Status


def share_to_msg(share: Share, stamp) -> FormationShare:
    """Return the FormationShare of ``share``.

    Parameters
    ----------
    share : Share
        The record to send.
    stamp : builtin_interfaces.msg.Time
        Time of the broadcast; the frame is ``map`` when the share carries a position.

    Returns
    -------
    FormationShare
        The message.
    """
    msg = FormationShare()
    msg.header.stamp = stamp
    # positions are in the map; without them the ranges are the sender's body measurements
    msg.header.frame_id = 'map' if share.has_position else f'{share.robot_id}/base_link'
    msg.robot_id = str(share.robot_id)
    msg.max_filtered_odour = float(share.max_filtered_odour)
    msg.neighbour_ids = [str(r) for r in share.neighbour_ids]
    msg.neighbour_ranges = [float(r) for r in share.neighbour_ranges]
    msg.has_position = bool(share.has_position)
    msg.position.x, msg.position.y, msg.position.z = (float(v) for v in share.position)
    msg.heading = float(share.heading)
    msg.crosswind_scale = float(share.crosswind_scale)
    msg.relayed_odour = float(share.relayed_odour)
    return msg


def share_from_msg(msg: FormationShare) -> Share:
    """Return the :class:`Share` a FormationShare carries (the header dropped)."""
    return Share(robot_id=msg.robot_id, max_filtered_odour=msg.max_filtered_odour,
                 neighbour_ids=tuple(msg.neighbour_ids),
                 neighbour_ranges=tuple(float(r) for r in msg.neighbour_ranges),
                 has_position=bool(msg.has_position),
                 position=(msg.position.x, msg.position.y, msg.position.z),
                 heading=msg.heading, crosswind_scale=msg.crosswind_scale,
                 relayed_odour=msg.relayed_odour)


def status_to_msg(status: Status, stamp, frame_id: str) -> TracerStatus:
    """Return the TracerStatus of ``status``.

    Parameters
    ----------
    status : Status
        The record to publish.
    stamp : builtin_interfaces.msg.Time
        Time of the control cycle.
    frame_id : str
        Frame of the robot-frame quantities (``<robot>/base_link``).

    Returns
    -------
    TracerStatus
        The message.
    """
    msg = TracerStatus()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.robot_id = str(status.robot_id)
    msg.mode = int(status.mode)
    for name in ('upwind_scale', 'crosswind_scale', 'vertical_scale', 'mean_left',
                 'mean_centre', 'mean_right', 'mean_front', 'mean_back', 'mean_top',
                 'mean_bottom', 'wind_direction', 'wind_direction_map', 'wind_speed',
                 'max_filtered_odour', 'linear_velocity', 'angular_velocity',
                 'heading_reference'):
        setattr(msg, name, float(getattr(status, name)))
    msg.active_neighbours = [str(r) for r in status.active_neighbours]
    msg.source_declared = bool(status.source_declared)
    return msg
