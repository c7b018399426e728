"""The follower and the lawnmower leader as their nodes run them, without ROS.

:class:`FollowerController` and :class:`LeaderController` own the cores of one vehicle and the
node's conventions around them (which inputs are used, what is sent on the modem, what is
shared). The ROS nodes (:mod:`range_follower.follower_node`, :mod:`range_follower.leader_node`)
convert each message to one call here; the headless runner (``plume_bringup.runner``) calls the
same methods with the simulated rigs' and modems' outputs. One implementation, two runners.

Every input is checked before it reaches a core (finite, within the bounds of
:mod:`formation_control.core.checks`, from a known vehicle, not older than the previous one);
a reject is counted by reason in the controller's ``rejects``
(:class:`plume_common.guards.RejectCounter`), which the nodes publish on ``/diagnostics``. The
references are finite by construction; a last guard turns one that is not into a stop (zero
speed, holding the heading), counted as ``output_not_finite``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np
from formation_control.core.checks import (heading_problem, odour_problem, position_problem,
                                           salinity_problem, SCALE_BOUND, speed_problem)
from plume_common.guards import finite, in_range, RejectCounter
from plume_common.payload import decode_request, PayloadError

from range_follower.core.follower import FollowerCore, FollowerParams, NODE_DEFAULTS
from range_follower.leader import leader_from_parameters

#: AcousticFrame kinds (plume_msgs/AcousticFrame constants)
KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1
#: s, a raw reply within this of an absorbed range is the same exchange
SAME_EXCHANGE = 1.0
#: m, an acoustic range beyond this is corrupt (the Micron modems reach ~1 km)
ACOUSTIC_RANGE_BOUND = 1.0e4


def piggyback_problem(heading: Optional[float], crosswind_scale: Optional[float],
                      vertical_scale: Optional[float]) -> Optional[str]:
    """Check the decoded fields of a ranging reply (None = not carried)."""
    if heading is not None and heading_problem(heading):
        return 'reply_heading_invalid'
    if crosswind_scale is not None and not in_range(crosswind_scale, 0.0, SCALE_BOUND):
        return 'reply_scale_invalid'
    if vertical_scale is not None and not in_range(vertical_scale, -SCALE_BOUND, SCALE_BOUND):
        return 'reply_scale_invalid'
    return None


def follower_values(values: Mapping[str, Any]) -> Dict[str, Any]:
    """Return the FollowerParams fields among a node's parameter values (lists as tuples)."""
    out = {}
    for f in dataclasses.fields(FollowerParams):
        if f.name in values:
            value = values[f.name]
            out[f.name] = tuple(value) if isinstance(value, list) else value
    return out


class FollowerController:
    """The follower vehicle: :class:`FollowerCore` plus the node's input and output rules.

    Parameters
    ----------
    values : mapping
        The follower node's parameter values (FollowerParams fields and
        :data:`~range_follower.core.follower.NODE_DEFAULTS` names; others ignored).
    robot_id : str
        Used when ``values['robot_id']`` is empty (the node takes its namespace).

    Raises
    ------
    ValueError
        Naming the parameter when a value is malformed.
    """

    def __init__(self, values: Mapping[str, Any], robot_id: str = '') -> None:
        extras = dict(NODE_DEFAULTS)
        extras.update({k: v for k, v in values.items() if k in NODE_DEFAULTS})
        self.robot_id = extras['robot_id'] or robot_id or 'follower'
        self.period = float(extras['control_period'])
        if not self.period > 0.0:
            raise ValueError('control_period: must be > 0 s')
        self.odour_source = extras['odour_source']
        if self.odour_source not in ('salinity', 'odour', 'none'):
            raise ValueError("odour_source: must be 'salinity', 'odour' or 'none', got "
                             f'{self.odour_source!r}')
        self.salinity_bound = float(extras['salinity_bound'])
        self.core = FollowerCore(FollowerParams.from_dict(follower_values(values)))
        self.own_heading: Optional[float] = None
        self.own_speed: Optional[float] = None
        self.last_range_t: Dict[str, float] = {}
        #: inputs accepted and rejected by reason (on /diagnostics)
        self.rejects = RejectCounter()
        #: (t, epsilon, delta, range_a, range_b, speed, heading, desired range) per cycle,
        #: the FollowerStatus fields the analysis reads
        self.status_log: List[tuple] = []

    def on_navigation(self, position: Sequence[float], yaw: float, surge: float,
                      t: float) -> None:
        """Own heading (rad, compass/AHRS) and surge speed (m/s) from navigation/odom."""
        if self.rejects.check(heading_problem(yaw) or speed_problem(surge)):
            self.own_heading = float(yaw)
            self.own_speed = float(surge)

    def on_salinity(self, salinity: float, t: float) -> None:
        """Salinity (ppt): the odour relayed is the freshness S_max - S (24.1)."""
        if self.odour_source == 'salinity' and self.rejects.check(salinity_problem(salinity)):
            self.core.on_odour(self.salinity_bound - float(salinity), t)   # (24.1)

    def on_odour(self, value: float, t: float) -> None:
        """Odour value (sensor units) when the follower carries an odour board."""
        if self.odour_source == 'odour' and self.rejects.check(odour_problem(value)):
            self.core.on_odour(float(value), t)

    def range_problem(self, responder: str, range_m: float, t: float,
                      heading: Optional[float] = None, crosswind_scale: Optional[float] = None,
                      vertical_scale: Optional[float] = None) -> Optional[str]:
        """Return why a completed ranging exchange is not used, or None."""
        if responder not in self.core.params.leader_ids:
            return 'range_foreign_id'
        if not finite(range_m, t):
            return 'range_not_finite'
        if not 0.0 <= float(range_m) <= ACOUSTIC_RANGE_BOUND:
            return 'range_out_of_range'
        if t < self.last_range_t.get(responder, -math.inf):
            return 'stamp_out_of_order'
        return piggyback_problem(heading, crosswind_scale, vertical_scale)

    def on_range(self, responder: str, range_m: float, t: float,
                 heading: Optional[float] = None, crosswind_scale: Optional[float] = None,
                 vertical_scale: Optional[float] = None) -> bool:
        """A completed ranging exchange with a leader; False if the responder is unknown.

        An exchange that fails :meth:`range_problem` is dropped and counted.
        """
        problem = self.range_problem(responder, range_m, t, heading, crosswind_scale,
                                     vertical_scale)
        if not self.rejects.check(problem):
            return problem != 'range_foreign_id'
        self.last_range_t[responder] = t
        self.core.on_range(responder, float(range_m), t, heading=heading,
                           crosswind_scale=crosswind_scale, vertical_scale=vertical_scale)
        return True

    def on_modem_rx(self, kind: int, source: str, payload: bytes, t: float) -> None:
        """A raw reply heard without its range still feeds the heading filter."""
        if kind != KIND_RANGE_REPLY:
            return
        if source not in self.core.params.leader_ids:
            self.rejects.reject('frame_foreign_id')
            return
        if abs(t - self.last_range_t.get(source, -math.inf)) < SAME_EXCHANGE:
            return   # already absorbed through modem/range
        self.rejects.check(None if self.core.on_reply_payload(source, bytes(payload), t)
                           else 'payload_invalid')

    def step(self, t: float) -> Dict[str, Any]:
        """Run one control cycle at ``t`` (s) and return what the node publishes.

        ``modem_tx`` (a ranging request, in its TDMA slot) and ``reference`` (speed m/s,
        heading rad, depth m); ``error`` when the core cannot command yet (e.g. the
        range-rate heading before the first navigation fix).
        """
        command: Dict[str, Any] = {}
        request = self.core.poll_request(t)
        if request is not None:
            command['modem_tx'] = (request[0], KIND_RANGE_REQUEST, bytes(request[1]))
        try:
            out = self.core.step(t, own_heading=self.own_heading, own_speed=self.own_speed)
        except ValueError as error:
            command['error'] = str(error)
            return command
        command['reference'] = (float(out.speed), float(out.heading), float(out.depth))
        if not finite(*command['reference']):      # last guard: a stop, holding the heading
            self.rejects.reject('output_not_finite')
            hold = next((h for h in (out.heading, self.own_heading) if finite(h)), 0.0)
            depth = float(out.depth) if finite(out.depth) else 0.0
            command['reference'] = (0.0, float(hold), depth)
        status = self.core.status()
        command['status'] = status
        self.status_log.append((t, status['common_mode_error'],
                                status['differential_mode_error'], status['range_a'],
                                status['range_b'], status['commanded_speed'],
                                status['commanded_heading'], status['desired_range']))
        return command


class LeaderController:
    """One lawnmower leader (Part III): path following with along-path coordination.

    Parameters
    ----------
    values : mapping
        The leader node's parameter values (:data:`range_follower.leader.LEADER_PARAMETERS`).
    robot_id : str
        Used when ``values['robot_id']`` is empty.
    """

    def __init__(self, values: Mapping[str, Any], robot_id: str = '') -> None:
        self.robot_id = values.get('robot_id') or robot_id
        self.core, self.partner, self.partner_id, self.period = leader_from_parameters(values)
        self.partner_seen = False
        self.pose: Optional[np.ndarray] = None
        self.relayed_odour = math.nan
        #: inputs accepted and rejected by reason (on /diagnostics)
        self.rejects = RejectCounter()

    def on_navigation(self, position: Sequence[float], yaw: float, surge: float,
                      t: float) -> None:
        """Own position (m, map; GPS on the ASV) and heading (rad, compass)."""
        problem = position_problem(position[0], position[1]) or heading_problem(yaw)
        if self.rejects.check(problem):
            self.pose = np.array([position[0], position[1], yaw], dtype=float)

    def on_share(self, share: Mapping, t: float) -> None:
        """The partner's shared position, projected on the path (its coordination state).

        The own share is ignored; a share from any other vehicle than the partner, or with
        a position that is not finite and bounded, is rejected and counted.
        """
        def field(name):                      # a share record or a mapping of its fields
            return share.get(name) if isinstance(share, Mapping) else getattr(share, name, None)

        sender = field('robot_id')
        if sender == self.robot_id:
            return
        if sender != self.partner_id:
            self.rejects.reject('share_foreign_id')
            return
        position = tuple(field('position') or ())
        problem = (position_problem(*position) if len(position) == 3
                   else 'share_position_invalid')
        if not self.rejects.check(problem and f'share_{problem}'):
            return
        if not field('has_position'):
            return
        self.partner.s = self.core.path.project(position[:2], self.partner.s)
        self.partner_seen = True

    def on_modem_rx(self, kind: int, source: str, payload: bytes, t: float) -> None:
        """Both leaders hear every ranging request: the follower's relayed odour (24.1)."""
        if kind != KIND_RANGE_REQUEST:
            return
        try:
            request = decode_request(bytes(payload))
        except PayloadError:
            self.rejects.reject('payload_invalid')
            return
        if request.max_filtered_odour is not None and \
                self.rejects.check(odour_problem(request.max_filtered_odour)):
            self.relayed_odour = request.max_filtered_odour

    def step(self, t: float) -> Dict[str, Any]:
        """Run one control cycle and return what the node publishes.

        ``reference``, the armed reply ``modem_tx`` (heading, 11.2.3) and the ``share`` of the
        own position; empty before the first navigation fix.
        """
        if self.pose is None:
            return {}
        partner = self.partner.coordination_state if self.partner_seen else None
        speed, heading = self.core.step(self.pose[:2], partner)
        if not finite(speed, heading):          # last guard: a stop, holding the heading
            self.rejects.reject('output_not_finite')
            speed, heading = 0.0, float(self.pose[2])
        share = {'robot_id': self.robot_id, 'max_filtered_odour': math.nan,
                 'neighbour_ids': [], 'neighbour_ranges': [], 'has_position': True,
                 'position': (float(self.pose[0]), float(self.pose[1]), 0.0),
                 'heading': float(self.pose[2]), 'crosswind_scale': 0.0,
                 'relayed_odour': float(self.relayed_odour)}
        return {'reference': (float(speed), float(heading), 0.0),
                'modem_tx': ('', KIND_RANGE_REPLY, self.core.reply_payload(float(self.pose[2]))),
                'share': share}
