"""The follower and the lawnmower leader as their nodes run them, without ROS.

:class:`FollowerController` and :class:`LeaderController` own the cores of one vehicle and the
node's conventions around them (which inputs are used, what is sent on the modem, what is
shared). The ROS nodes (:mod:`range_follower.follower_node`, :mod:`range_follower.leader_node`)
convert each message to one call here; the headless runner (``plume_bringup.runner``) calls the
same methods with the simulated rigs' and modems' outputs. One implementation, two runners.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np
from plume_common.payload import decode_request, PayloadError

from range_follower.core.follower import FollowerCore, FollowerParams, NODE_DEFAULTS
from range_follower.leader import leader_from_parameters

#: AcousticFrame kinds (plume_msgs/AcousticFrame constants)
KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1
#: s, a raw reply within this of an absorbed range is the same exchange
SAME_EXCHANGE = 1.0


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
        #: (t, epsilon, delta, range_a, range_b, speed, heading, desired range) per cycle,
        #: the FollowerStatus fields the analysis reads
        self.status_log: List[tuple] = []

    def on_navigation(self, position: Sequence[float], yaw: float, surge: float,
                      t: float) -> None:
        """Own heading (rad, compass/AHRS) and surge speed (m/s) from navigation/odom."""
        self.own_heading = float(yaw)
        self.own_speed = float(surge)

    def on_salinity(self, salinity: float, t: float) -> None:
        """Salinity (ppt): the odour relayed is the freshness S_max - S (24.1)."""
        if self.odour_source == 'salinity' and math.isfinite(salinity):
            self.core.on_odour(self.salinity_bound - float(salinity), t)   # (24.1)

    def on_odour(self, value: float, t: float) -> None:
        """Odour value (sensor units) when the follower carries an odour board."""
        if self.odour_source == 'odour' and math.isfinite(value):
            self.core.on_odour(float(value), t)

    def on_range(self, responder: str, range_m: float, t: float,
                 heading: Optional[float] = None, crosswind_scale: Optional[float] = None,
                 vertical_scale: Optional[float] = None) -> bool:
        """A completed ranging exchange with a leader; False if the responder is unknown."""
        if responder not in self.core.params.leader_ids:
            return False
        self.last_range_t[responder] = t
        self.core.on_range(responder, float(range_m), t, heading=heading,
                           crosswind_scale=crosswind_scale, vertical_scale=vertical_scale)
        return True

    def on_modem_rx(self, kind: int, source: str, payload: bytes, t: float) -> None:
        """A raw reply heard without its range still feeds the heading filter."""
        if kind != KIND_RANGE_REPLY or source not in self.core.params.leader_ids:
            return
        if abs(t - self.last_range_t.get(source, -math.inf)) < SAME_EXCHANGE:
            return   # already absorbed through modem/range
        self.core.on_reply_payload(source, bytes(payload), t)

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

    def on_navigation(self, position: Sequence[float], yaw: float, surge: float,
                      t: float) -> None:
        """Own position (m, map; GPS on the ASV) and heading (rad, compass)."""
        self.pose = np.array([position[0], position[1], yaw], dtype=float)

    def on_share(self, share: Mapping, t: float) -> None:
        """The partner's shared position, projected on the path (its coordination state)."""
        def field(name):                      # a share record or a mapping of its fields
            return share.get(name) if isinstance(share, Mapping) else getattr(share, name, None)

        if field('robot_id') != self.partner_id or not field('has_position'):
            return
        self.partner.s = self.core.path.project(tuple(field('position'))[:2], self.partner.s)
        self.partner_seen = True

    def on_modem_rx(self, kind: int, source: str, payload: bytes, t: float) -> None:
        """Both leaders hear every ranging request: the follower's relayed odour (24.1)."""
        if kind != KIND_RANGE_REQUEST:
            return
        try:
            request = decode_request(bytes(payload))
        except PayloadError:
            return
        if request.max_filtered_odour is not None:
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
        share = {'robot_id': self.robot_id, 'max_filtered_odour': math.nan,
                 'neighbour_ids': [], 'neighbour_ranges': [], 'has_position': True,
                 'position': (float(self.pose[0]), float(self.pose[1]), 0.0),
                 'heading': float(self.pose[2]), 'crosswind_scale': 0.0,
                 'relayed_odour': float(self.relayed_odour)}
        return {'reference': (float(speed), float(heading), 0.0),
                'modem_tx': ('', KIND_RANGE_REPLY, self.core.reply_payload(float(self.pose[2]))),
                'share': share}
