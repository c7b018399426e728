"""Typed records the tracer exchanges: its radio share and its status (ROS-free).

:class:`Share` has exactly the fields of ``plume_msgs/FormationShare`` and :class:`Status`
exactly those of ``plume_msgs/TracerStatus`` (the headers aside), so the nodes convert them
field by field (:mod:`formation_control.messages`) and the headless runner passes them
between controllers as the radio topic would. Both are frozen: one share object may be held
by every team mate that heard it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping, Tuple


@dataclasses.dataclass(frozen=True)
class Share:
    """What one robot broadcasts to its team mates each control cycle (17.2.1, 24.2).

    The defaults are what a receiver assumes of a field the sender did not fill: no odour
    value, no ranges, no position.
    """

    robot_id: str = ''                                      #: sender
    max_filtered_odour: float = math.nan                    #: sender's max filter (sensor units)
    neighbour_ids: Tuple[str, ...] = ()                     #: neighbours measured this cycle
    neighbour_ranges: Tuple[float, ...] = ()                #: m, same order (17.2.1)
    has_position: bool = False                              #: position/heading valid (ASVs)
    position: Tuple[float, float, float] = (0.0, 0.0, 0.0)  #: m, map frame
    heading: float = 0.0                                    #: rad, map frame, CCW from x
    crosswind_scale: float = 0.0                            #: s_cw of the sender (0 if n/a)
    relayed_odour: float = math.nan                         #: follower's odour relayed (24.1)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> 'Share':
        """Build a share from a mapping of its fields; missing ones take the defaults.

        Parameters
        ----------
        values : mapping
            Field names of :class:`Share` (those of plume_msgs/FormationShare).

        Returns
        -------
        Share
            The share; sequences become tuples.

        Raises
        ------
        ValueError
            Naming a key that is not a field.
        """
        unknown = sorted(set(values) - set(FIELDS_SHARE))
        if unknown:
            raise ValueError(f'share: unknown field(s) {unknown}')
        fields = dict(values)
        for name in ('neighbour_ids', 'neighbour_ranges', 'position'):
            if name in fields:
                fields[name] = tuple(fields[name])
        return cls(**fields)


@dataclasses.dataclass(frozen=True)
class Status:
    """Internal state of one tracer after a control cycle (plume_msgs/TracerStatus).

    Quantities that do not apply (a 2D formation's ``mean_top``, a single robot's scales) are
    NaN, the default.
    """

    robot_id: str = ''                          #: robot running the tracer
    mode: int = 0                               #: TracerStatus MODE_* (core.modes)
    upwind_scale: float = math.nan              #: s_uw (17.6)
    crosswind_scale: float = math.nan           #: s_cw (17.7 / 17.14)
    vertical_scale: float = math.nan            #: s_v (20.4-20.6); 1 in 2D
    mean_left: float = math.nan                 #: c_l (17.1.1), sensor units
    mean_centre: float = math.nan               #: c_c
    mean_right: float = math.nan                #: c_r
    mean_front: float = math.nan                #: c_f (19.2)
    mean_back: float = math.nan                 #: c_b (19.2)
    mean_top: float = math.nan                  #: c_t (20.6)
    mean_bottom: float = math.nan               #: c_b(ottom) (20.6)
    wind_direction: float = math.nan            #: rad, filtered, robot frame (17.1-17.2)
    wind_direction_map: float = math.nan        #: rad, map frame
    wind_speed: float = math.nan                #: m/s
    max_filtered_odour: float = math.nan        #: own max filter (sensor units)
    linear_velocity: float = math.nan           #: m/s, commanded v (17.12)
    angular_velocity: float = math.nan          #: rad/s, commanded omega (17.13)
    heading_reference: float = math.nan         #: rad, (24.13) or psi_f (19.5)
    active_neighbours: Tuple[str, ...] = ()     #: the hybrid graph's neighbours (17.2.3)
    source_declared: bool = False               #: source declared (19.2)


#: field names in message order
FIELDS_SHARE = tuple(f.name for f in dataclasses.fields(Share))
FIELDS_STATUS = tuple(f.name for f in dataclasses.fields(Status))
