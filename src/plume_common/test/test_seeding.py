"""Seeded streams: the first draws are pinned to those of the original derivations.

The expected numbers were drawn from the stream derivations these functions replace (the
world's ``child_rng``, the sim drivers' ``driver_generator``), so a change that would alter
every seeded mission fails here.
"""

import numpy as np
import pytest

from plume_common.seeding import driver_stream, robot_seed, stream


@pytest.mark.parametrize('seed, label, first, integer', [
    (0, 'plume', 0.456648587664388, 4211839814132943843),
    (42, 'flow', 0.1378021617411347, 1271000605221321416),
    (7, 'wind/k1', 0.7383943572792844, 6810485867101106949),
    (-1, 'start', 0.44485998447910025, 4103109141160183340),           # low 32 bits of -1
    (2 ** 33 + 5, 'acoustic', 0.656803060783982, 6057938984555607621),  # low 32 bits
])
def test_stream_first_draws(seed, label, first, integer):
    assert stream(seed, label).random() == first
    assert stream(seed, label).integers(0, 2 ** 63) == integer


@pytest.mark.parametrize('seed, robot, driver, first, integer', [
    (42, 'k1', 'wind_driver', 0.7906949559013693, 7292873745942809985),
    (1005, 'leader_a', 'modem_driver', 0.24508193646153975, 2260481879497584902),
    (0, 'k2', 'odour_driver', 0.6513182249826549, 6007350303398907729),
])
def test_driver_stream_first_draws(seed, robot, driver, first, integer):
    assert driver_stream(seed, robot, driver).random() == first
    assert driver_stream(seed, robot, driver).integers(0, 2 ** 63) == integer


def test_streams_are_independent_of_each_other():
    a = stream(3, 'wind/k1').normal(size=1000)
    b = stream(3, 'wind/k2').normal(size=1000)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.1
    assert not np.array_equal(driver_stream(3, 'k1', 'wind_driver').random(4),
                              driver_stream(3, 'k2', 'wind_driver').random(4))


def test_robot_seed():
    assert robot_seed(5, 0) == 1005
    assert robot_seed(5, 1) == 2005
    assert robot_seed(0, 29) == 30000
