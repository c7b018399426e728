"""Seeded random streams: one independent ``numpy`` generator per (seed, label).

Every stream of a simulated mission is derived from the mission seed and a fixed label, so
adding a robot or a sensor does not change the noise any other part of the mission draws:

- :func:`stream` (the world's ``plume``, ``flow``, ``acoustic``, ... and the headless
  runners' ``start``, ``wind/<robot>``, ...);
- :func:`driver_stream`, the stream of one sim driver node of one robot;
- :func:`robot_seed`, the ``seed`` parameter the launcher gives every node of a robot.
"""

from __future__ import annotations

import zlib

import numpy as np


def stream(seed: int, label: str) -> np.random.Generator:
    """Return the generator of stream ``label`` for seed ``seed``.

    Parameters
    ----------
    seed : int
        Mission (world) seed; only its low 32 bits are used.
    label : str
        Name of the stream, e.g. ``'plume'`` or ``'wind/k1'``.

    Returns
    -------
    numpy.random.Generator
        Seeded with ``SeedSequence([seed & 0xFFFFFFFF, crc32(label)])``.
    """
    return np.random.default_rng(np.random.SeedSequence([int(seed) & 0xFFFFFFFF,
                                                         zlib.crc32(label.encode())]))


def driver_stream(seed: int, robot_id: str, driver: str) -> np.random.Generator:
    """Return the generator of sim driver node ``driver`` of robot ``robot_id``.

    A headless runner that wants the very noise samples of the ROS graph builds its sensor
    models with ``driver_stream(robot_seed(seed, index), 'k1', 'wind_driver')``.

    Parameters
    ----------
    seed : int
        The node's ``seed`` parameter (non-negative).
    robot_id : str
        Robot name, e.g. ``'k1'``.
    driver : str
        Node name, e.g. ``'wind_driver'``.

    Returns
    -------
    numpy.random.Generator
        Seeded with ``[seed, crc32('<robot_id>/<driver>')]``.
    """
    return np.random.default_rng([int(seed), zlib.crc32(f'{robot_id}/{driver}'.encode())])


def robot_seed(mission_seed: int, robot_index: int) -> int:
    """Return the ``seed`` parameter of every node of robot ``robot_index``.

    Parameters
    ----------
    mission_seed : int
        The mission's seed.
    robot_index : int
        Position of the robot in the mission's robot list (0 for the first).

    Returns
    -------
    int
        ``mission_seed + 1000 (1 + robot_index)``.
    """
    return int(mission_seed) + 1000 * (1 + int(robot_index))
