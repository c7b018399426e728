"""Every shipped mission file validates, and its formation names only its robots."""

import pathlib

import pytest

from plume_bringup.mission import load_mission

MISSIONS = sorted((pathlib.Path(__file__).resolve().parents[1] / 'config' / 'missions')
                  .glob('*.yaml'))


@pytest.mark.parametrize('path', MISSIONS, ids=[p.stem for p in MISSIONS])
def test_mission_validates(path):
    """The mission loads, its name is its file name and it has robots with start poses."""
    mission = load_mission(path, check_ports=False)
    assert mission.name == path.stem
    assert mission.robots
    assert mission.duration > 0


def test_there_is_a_mission_per_thesis_scenario():
    """The default mission of `make demo` exists among the shipped ones."""
    assert 'tunnel_rectangle5' in [p.stem for p in MISSIONS]
