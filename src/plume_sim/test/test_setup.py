"""The world set-up file (plume_sim.core.setup): the one thing the world node builds from."""

import numpy as np
import pytest

from plume_sim.core.setup import (build_world, check_world_setup, parse_robot_spec,
                                  read_world_setup, setup_events, setup_from_specs,
                                  write_world_setup)

SETUP = {
    'name': 'setup_test', 'seed': 4,
    'world': {'scenario': 'wind_tunnel', 'time_step': 0.032,
              'overrides': {'acoustic': {'loss_probability': 0.0}}},
    'robots': [{'name': 'k1', 'platform': 'khepera4',
                'start': {'x': 1.0, 'y': 1.9, 'z': 0.0, 'yaw': 0.5}},
               {'name': 'm1', 'platform': 'medusa',
                'start': {'x': 5.0, 'y': 1.0, 'z': 0.0, 'yaw': 0.0}, 'modem': False}],
    'events': [{'t': 1.0, 'set_mode': 'stopped'},
               {'t': 2.0, 'silence': 'k1'}],
}


def test_round_trip_builds_the_same_world(tmp_path):
    """Written, read back and built: the poses, seed and world events of the set-up."""
    path = write_world_setup(tmp_path / 'world.yaml', SETUP)
    setup = read_world_setup(str(path))
    assert setup == check_world_setup(SETUP)
    world = build_world(setup)
    assert world.robot_names == ['k1', 'm1'] and world.seed == 4
    np.testing.assert_allclose(world.pose('k1'), [1.0, 1.9, 0.0, 0.5])
    assert world.acoustic.modems == []            # modem: false overrides the MEDUSA's
    events = setup_events(setup, world)
    assert [(e.t, e.action, e.index) for e in events] == [(2.0, 'silence', 1)]
    # the same set-up gives the same plume (seeded world)
    again = build_world(setup)
    for _ in range(20):
        world.step()
        again.step()
    np.testing.assert_array_equal(world.filaments()[0], again.filaments()[0])


def test_specs_without_a_file():
    """The node's scenario + robots parameters become a set-up too."""
    setup = setup_from_specs('webots', ['k1 khepera3 5 2 0 0', ''], seed=7)
    assert setup['name'] == 'webots' and setup['seed'] == 7 and setup['events'] == []
    assert setup['robots'] == [parse_robot_spec('k1 khepera3 5 2 0 0')]
    with pytest.raises(ValueError, match='name platform x y z yaw'):
        parse_robot_spec('k1 khepera3 1 2')
    with pytest.raises(ValueError, match='non-numeric'):
        parse_robot_spec('k1 khepera3 a 2 0 0')


@pytest.mark.parametrize('change, message', [
    (lambda s: s.pop('robots'), r"missing key\(s\) \['robots'\]"),
    (lambda s: s.update(mission={}), r"unknown key\(s\) \['mission'\]"),
    (lambda s: s.update(seed=-1), 'seed: expected a non-negative integer'),
    (lambda s: s.update(world={'time_step': 0.1}), 'world: expected a world block'),
    (lambda s: s['robots'][0]['start'].pop('yaw'), r'robots\[0\].start: expected an explicit'),
    (lambda s: s['robots'][0]['start'].update(x='a'), r'robots\[0\].start.x: expected a'),
    (lambda s: s['robots'][1].update(role='leader'), r"robots\[1\]: unknown field\(s\)"),
    (lambda s: s['robots'][1].update(name='k1'), r"duplicate name\(s\) \['k1'\]"),
    (lambda s: s.update(events={'t': 1}), 'events: expected a list'),
])
def test_malformed_set_ups_name_the_field(change, message):
    """Each contract violation raises ValueError naming the field."""
    import copy
    setup = copy.deepcopy(SETUP)
    change(setup)
    with pytest.raises(ValueError, match=message):
        check_world_setup(setup)


def test_missing_or_broken_files_are_named(tmp_path):
    """A missing file, broken YAML or a mission file (not a set-up) name the file."""
    with pytest.raises(ValueError, match='does not exist'):
        read_world_setup(str(tmp_path / 'nope.yaml'))
    broken = tmp_path / 'broken.yaml'
    broken.write_text('name: [unclosed\n')
    with pytest.raises(ValueError, match='not valid YAML'):
        read_world_setup(str(broken))
    mission = tmp_path / 'mission.yaml'
    mission.write_text('mission:\n  name: x\n')
    with pytest.raises(ValueError, match=f'world_file {mission}: unknown key'):
        read_world_setup(str(mission))
