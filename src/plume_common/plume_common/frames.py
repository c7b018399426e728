"""Coordinate frames of the graph, after REP 105 (ROS-free).

- ``map``: the world-fixed frame of the arena (x downwind-to-upwind in the tunnel, z up);
- ``<robot>/odom``: each robot's odometry frame. In simulation it coincides with ``map`` (a
  static identity transform), because the world knows the true pose. On hardware the robot's
  base driver publishes ``<robot>/odom -> <robot>/base_link`` from its own odometry;
- ``<robot>/base_link``: the robot's body (x forward, z up), moved by ``/tf``;
- sensor frames, fixed on the body (``/tf_static``): ``<robot>/odour_sensor`` (raised by the
  platform's odour sensor height), ``<robot>/wind_sensor``, ``<robot>/ir_ring``,
  ``<robot>/gps``, ``<robot>/salinity_probe`` and ``<robot>/modem``.

Every stamped message of the graph names one of these frames. :func:`frame_problems` checks a
set of used frames against a tree of transforms, and tests run it over recorded bags.
"""

from __future__ import annotations

from typing import Dict, Iterable, List, Mapping, Tuple

MAP = 'map'
#: sensor frames on every body, with their offset from base_link (m); the odour sensor's
#: height comes from the platform (odour_sensor_height)
SENSOR_FRAMES: Dict[str, Tuple[float, float, float]] = {
    'odour_sensor': (0.0, 0.0, 0.0), 'wind_sensor': (0.0, 0.0, 0.0),
    'ir_ring': (0.0, 0.0, 0.0), 'gps': (0.0, 0.0, 0.0), 'salinity_probe': (0.0, 0.0, 0.0),
    'modem': (0.0, 0.0, 0.0)}

Transform = Tuple[str, str, Tuple[float, float, float], Tuple[float, float, float, float]]


def odom(robot: str) -> str:
    """Return the odometry frame of ``robot``."""
    return f'{robot}/odom'


def base_link(robot: str) -> str:
    """Return the body frame of ``robot``."""
    return f'{robot}/base_link'


def sensor(robot: str, name: str) -> str:
    """Return a sensor frame of ``robot`` (``name`` in :data:`SENSOR_FRAMES`)."""
    if name not in SENSOR_FRAMES:
        raise ValueError(f'unknown sensor frame {name!r}; known: {sorted(SENSOR_FRAMES)}')
    return f'{robot}/{name}'


def static_transforms(robot: str, odour_sensor_height: float = 0.0,
                      odom_in_map: bool = True) -> List[Transform]:
    """Return the fixed transforms of one robot: ``(parent, child, xyz, quaternion xyzw)``.

    ``odom_in_map``: include ``map -> <robot>/odom`` as the identity (simulation, or a robot
    whose odometry is already in the map frame).
    """
    identity = (0.0, 0.0, 0.0, 1.0)
    out: List[Transform] = []
    if odom_in_map:
        out.append((MAP, odom(robot), (0.0, 0.0, 0.0), identity))
    for name, offset in SENSOR_FRAMES.items():
        if name == 'odour_sensor':
            offset = (offset[0], offset[1], offset[2] + float(odour_sensor_height))
        out.append((base_link(robot), sensor(robot, name), offset, identity))
    return out


def frame_problems(parents: Mapping[str, str], used: Iterable[str], root: str = MAP
                   ) -> List[str]:
    """Return one line per used frame that does not reach ``root`` through ``parents``.

    ``parents`` maps each child frame to its parent (the union of ``/tf`` and ``/tf_static``).
    An empty frame id is a problem too, and so is a cycle.
    """
    problems = []
    for frame in sorted(set(used)):
        if not frame:
            problems.append('a message has an empty frame_id')
            continue
        seen, node = set(), frame
        while node != root:
            if node in seen or node not in parents:
                chain = ' -> '.join([*sorted(seen), node]) if seen else node
                problems.append(f'frame {frame!r} does not reach {root!r} (stops at {chain})')
                break
            seen.add(node)
            node = parents[node]
    return problems
