"""The world set-up of a mission run: one dict for the world node's file and the headless world."""

import numpy as np

from plume_bringup.mission import load_mission
from plume_bringup.runner import HeadlessMission
from plume_bringup.starts import resolve_start
from plume_bringup.world_setup import world_setup, write_world_setup
from plume_sim.core.setup import build_world, read_world_setup, setup_events


def test_recipe_overrides_and_events_are_resolved_into_the_set_up(tmp_path):
    """A start recipe becomes explicit poses (per seed), overrides and events are carried."""
    overrides = {'world.overrides.wind_speed': 0.5,
                 'events': [{'t': 5.0, 'set_mode': 'windless'}, {'t': 9.0, 'silence': 'k2'}]}
    mission = load_mission('table18_1_line3', check_ports=False, overrides=overrides)
    assert mission.start                                 # a recipe, not poses
    setup = world_setup(mission, seed=4)
    resolved = resolve_start(mission, 4)
    assert setup['name'] == mission.name and setup['seed'] == 4
    assert setup['world']['overrides']['wind_speed'] == 0.5
    assert [r['start'] for r in setup['robots']] == [
        {k: float(r.start[k]) for k in ('x', 'y', 'z', 'yaw')} for r in resolved.robots]
    assert world_setup(mission, seed=5)['robots'] != setup['robots']     # seeded recipe
    world = build_world(setup)
    assert [e.action for e in setup_events(setup, world)] == ['silence']  # the world's part
    # the file the launcher writes reads back as the same set-up
    path = write_world_setup(tmp_path / 'world.yaml', mission, 4)
    assert read_world_setup(str(path)) == setup


def test_the_headless_world_is_the_world_nodes(tmp_path):
    """The runner's World is built from the same set-up as the world node's file."""
    mission = resolve_start(load_mission('tunnel_line3', check_ports=False), 1)
    run = HeadlessMission(mission, 1)
    node_world = build_world(read_world_setup(str(write_world_setup(
        tmp_path / 'world.yaml', mission, 1))))
    assert run.world.robot_names == node_world.robot_names
    for name in node_world.robot_names:
        np.testing.assert_array_equal(run.world.pose(name), node_world.pose(name))
    np.testing.assert_array_equal(run.world.filaments()[0], node_world.filaments()[0])
