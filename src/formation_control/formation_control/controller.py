"""The tracer as its node runs it, without ROS: inputs in, commands out (one implementation).

:class:`TracerController` owns the :class:`~formation_control.core.TracerCore` of one robot and
the node's conventions around it: which readings are used, how a GPS fix becomes a map
position, when a marine leader arms its modem's transponder reply. The ROS node
(:mod:`formation_control.tracer_node`) converts each message to one call here; the headless
runner (``plume_bringup.runner``) calls the same methods with the simulated rigs' samples, so
the graph and the headless runs share this code, not a copy of it.

Inputs are duck-typed: a reading passes if it has the attributes named (a plume_msgs message
or a rig sample). Every input is checked before it reaches the core (the core's ``add_*``
return a reject reason, :mod:`formation_control.core.checks`); rejects are counted by reason
in :attr:`TracerController.rejects`, which the node publishes on ``/diagnostics``. The command
of :meth:`TracerController.step` is finite by construction; a last guard replaces one that is
not by a stop (zero twist / zero speed), counted as ``output_not_finite``: a stop, not a
skipped publish, because the world's lockstep paces on the stamped commands.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple, Union

from plume_common.geodesy import geodetic_to_enu
from plume_common.guards import finite, in_range, RejectCounter
from plume_common.payload import decode_request, encode_reply, PayloadError

from formation_control.config import load_formation, NODE_PARAMETERS, params_from_mapping
from formation_control.core import NeighbourMeasurement, Share, TracerCore, TracerParams
from formation_control.core.checks import message_stamp_problem, SENSOR_EXPIRY, speed_problem

#: AcousticFrame kinds (plume_msgs/AcousticFrame constants)
KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1
#: range of s_cw the reply payload can carry (plume_common.payload SCALE_MAX)
REPLY_SCALE_MAX = 4.0


def parameter_names() -> set:
    """Return the tracer node's parameter names (core gains and node-level settings)."""
    return set(TracerParams.field_names()) | set(NODE_PARAMETERS)


class TracerController:
    """One robot's tracer: :class:`TracerCore` plus the node's input and output rules.

    Parameters
    ----------
    values : mapping
        The tracer node's parameter values (names of :func:`parameter_names`; others ignored,
        as ROS ignores undeclared parameters).
    robot_id : str
        Used when ``values['robot_id']`` is empty (the node takes its namespace).
    where : str
        Prefix of error messages (the node's name).

    Raises
    ------
    ValueError
        Naming the parameter when a value is malformed or a formation file is missing.
    """

    def __init__(self, values: Mapping[str, Any], robot_id: str = '',
                 where: str = 'tracer') -> None:
        names = parameter_names()
        params, extras = params_from_mapping({k: v for k, v in values.items() if k in names},
                                             where=where)
        self.robot_id = extras['robot_id'] or robot_id
        if not self.robot_id:
            raise ValueError('robot_id: empty and the node has no namespace to take it from')
        formation = load_formation(extras['formation_file'])
        finding = (load_formation(extras['finding_formation_file'])
                   if extras['finding_formation_file'] else None)
        if finding is not None and self.robot_id not in finding.robot_ids:
            finding = None
        self.core = TracerCore(params, self.robot_id, formation, finding)
        self.extras = extras
        self.period = float(extras['control_period'])
        if not self.period > 0.0:
            raise ValueError(f'{where}.control_period: must be > 0 s, got {self.period}')
        self.odour_input = extras['odour_input']
        if self.odour_input not in ('odour', 'salinity'):
            raise ValueError(f"{where}.odour_input: must be 'odour' or 'salinity', got "
                             f'{self.odour_input!r}')
        self.origin = (float(extras['gps_origin_latitude']),
                       float(extras['gps_origin_longitude']))
        self.marine = params.marine_leader
        self.heading = math.nan
        self.output = None
        leaders = [r for r in formation.robot_ids if r != formation.follower_id]
        self.reply_address = leaders.index(self.robot_id) if self.robot_id in leaders else 0
        #: inputs accepted and rejected by reason (plume_common.guards; on /diagnostics)
        self.rejects = RejectCounter()

    def stamp_ok(self, stamp: float, t: float, expiry: Optional[float] = SENSOR_EXPIRY) -> bool:
        """Check a message stamp (s; 0 = unstamped) at ``t``; a bad one is counted, False."""
        problem = message_stamp_problem(stamp, t, expiry)
        if problem:
            self.rejects.reject(problem)
            return False
        return True

    # ------------------------------------------------------------------ inputs
    def on_wind(self, reading: Any, t: float) -> None:
        """Anemometer reading: ``direction`` (rad, robot frame), ``speed``, variance."""
        self.rejects.check(self.core.add_wind(reading.direction, reading.speed, t,
                                              reading.direction_variance))

    def on_odour(self, value: float, ready: bool, t: float) -> None:
        """Odour value (sensor units) once the driver's baseline is ready (simulated: always)."""
        if self.odour_input == 'odour' and ready:
            self.rejects.check(self.core.add_odour(value, t))

    def on_salinity(self, salinity: float, t: float) -> None:
        """Salinity (ppt) of a marine leader (24.1)."""
        if self.odour_input == 'salinity':
            self.rejects.check(self.core.add_salinity(salinity, t))

    def on_ranges(self, measurements: Iterable[Any], t: float) -> None:
        """One IR board cycle: items with ``neighbour_id``, ``range``, ``bearing``, elevation."""
        for m in measurements:
            self.rejects.check(self.core.add_range(NeighbourMeasurement(
                str(m.neighbour_id), m.range, m.bearing, m.elevation, t)))

    def on_wheels(self, left: float, right: float, t: float) -> None:
        """Wheel travel (m) since the previous encoder reading."""
        self.rejects.check(self.core.add_odometry(left, right, t))

    def on_compass(self, heading: float, t: float) -> None:
        """Compass heading (rad, map frame)."""
        if self.rejects.check(self.core.add_pose(heading=heading)):
            self.heading = heading

    def on_fix(self, latitude: float, longitude: float, t: float) -> None:
        """GPS fix (deg): the map position on the local tangent plane at the GPS origin."""
        if not finite(latitude, longitude):
            self.rejects.reject('fix_not_finite')      # also a receiver without a fix
        elif not (in_range(latitude, -90.0, 90.0) and in_range(longitude, -180.0, 180.0)):
            self.rejects.reject('fix_out_of_range')
        else:
            self.rejects.check(self.core.add_pose(
                position=geodetic_to_enu(latitude, longitude, *self.origin)))

    def on_navigation(self, position: Sequence[float], yaw: float, surge: float,
                      t: float) -> None:
        """Navigation solution: marine leaders' position and heading; the altitude (m)."""
        problem = speed_problem(surge)
        if problem:
            self.rejects.reject(problem)
            return
        if self.marine:
            problem = self.core.add_pose(position=(position[0], position[1]), heading=yaw)
            if problem is None:
                self.heading = yaw
        problem = problem or self.core.add_pose(altitude=position[2])
        self.rejects.check(problem)

    def on_modem_rx(self, kind: int, source: str, payload: bytes, t: float) -> Optional[str]:
        """A frame heard by the modem: the follower's odour relayed in its requests (24.1).

        Returns the decoding problem of a malformed request (the node logs it), else None.
        """
        if kind != KIND_RANGE_REQUEST or not self.core.formation.follower_id:
            return None
        try:
            request = decode_request(bytes(payload))
        except PayloadError as error:
            self.rejects.reject('payload_invalid')
            return str(error)
        if request.max_filtered_odour is not None:
            self.rejects.check(self.core.add_follower_odour(request.max_filtered_odour, t))
        return None

    def on_share(self, share: Union[Share, Mapping[str, Any]], t: float) -> None:
        """A team mate's :class:`Share` (or a mapping of its fields); own shares are ignored.

        Shares of robots outside the formations, with inconsistent lengths or implausible
        values are rejected and counted (:func:`formation_control.core.checks.share_problem`).
        """
        if not isinstance(share, Share):
            try:
                share = Share.from_mapping(share)
            except (TypeError, ValueError):
                self.rejects.reject('share_malformed')
                return
        if share.robot_id != self.robot_id:
            self.rejects.check(self.core.add_share(share, t))

    def set_mode(self, mode: int) -> Tuple[bool, str]:
        """Switch the mode (the ``tracer/set_mode`` service); return (accepted, message)."""
        return self.core.set_mode(int(mode))

    # ------------------------------------------------------------------ output
    def step(self, t: float) -> Dict[str, Any]:
        """One control cycle at ``t`` (s): what the node publishes.

        Returns
        -------
        dict
            ``share`` and ``status`` (the :class:`~formation_control.core.Share` and
            :class:`~formation_control.core.Status` records of FormationShare / TracerStatus);
            ``twist`` (v m/s, omega rad/s, vz m/s) for wheeled robots, or for marine leaders
            ``reference`` (speed m/s, heading rad, depth m) and, once the heading is known,
            ``modem_tx`` (destination, kind, payload): the armed transponder reply carrying the
            heading (11.2.3) and s_cw (26.1).
        """
        out = self.core.step(t)
        self.output = out
        command: Dict[str, Any] = {'share': out.share, 'status': out.status}
        if self.marine:
            command['reference'] = (float(out.speed) if math.isfinite(out.speed) else 0.0,
                                    float(out.heading) if math.isfinite(out.heading) else 0.0,
                                    0.0)
            if math.isfinite(self.heading):
                scale = float(self.core.crosswind_scale)
                scale = min(max(scale, 0.0), REPLY_SCALE_MAX) if math.isfinite(scale) else 0.0
                vertical = None        # s_v (26.2) only when the leaders scale vertically
                if self.core.params.vertical_gain > 0.0:
                    vertical = float(self.core.vertical_scale)
                    vertical = (min(max(vertical, 0.0), REPLY_SCALE_MAX)
                                if math.isfinite(vertical) else 0.0)
                command['modem_tx'] = ('', KIND_RANGE_REPLY, encode_reply(
                    self.reply_address, self.heading, scale, vertical))
        else:
            command['twist'] = (float(out.linear_velocity), float(out.angular_velocity),
                                float(out.vertical_velocity))
        return self.guard_output(command)

    def guard_output(self, command: Dict[str, Any]) -> Dict[str, Any]:
        """Last guard before a publish: a non-finite command becomes a stop (counted).

        A stop rather than no command: the world's lockstep paces on the stamped commands,
        so a skipped one would hold the world until its sync timeout.
        """
        if 'twist' in command and not finite(*command['twist']):
            self.rejects.reject('output_not_finite')
            command['twist'] = (0.0, 0.0, 0.0)
        if 'reference' in command and not finite(*command['reference']):
            self.rejects.reject('output_not_finite')      # zero speed, hold the heading
            command['reference'] = (0.0, self.heading if finite(self.heading) else 0.0, 0.0)
        return command

    @property
    def mode(self) -> int:
        """The tracer's mode (TracerStatus.MODE_*)."""
        return int(self.output.mode) if self.output is not None else int(self.core.mode)

    @property
    def declared(self) -> bool:
        """True once the source is declared (19.2)."""
        return bool(self.output is not None and self.output.status.source_declared)
