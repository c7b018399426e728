"""Mission overrides (--set) and the checks of what a mission pulls in, before anything runs."""

import pytest

from plume_bringup.mission import apply_overrides, load_mission, MissionError, parse_override
from plume_bringup.starts import resolve_start


def test_overrides_reach_nested_fields_robots_by_index_name_and_wildcard():
    mission = load_mission('tunnel_rectangle5', check_ports=False, overrides={
        'duration': 50, 'robots.k2.start.x': 3.0, 'robots[0].start.y': 1.0,
        'world.overrides.wind_speed': 0.5,
        'robots.*.params.tracer.centring_gain': 10.0})
    assert mission.duration == 50.0
    assert mission.robot('k2').start['x'] == 3.0
    assert mission.robot('k1').start['y'] == 1.0
    assert mission.world['overrides'] == {'wind_speed': 0.5}
    assert all(r.params == {'tracer': {'centring_gain': 10.0}} for r in mission.robots)


def test_override_values_are_yaml_and_bad_paths_are_named():
    assert parse_override('world.overrides.wind_speed=0.5') == ('world.overrides.wind_speed', 0.5)
    assert parse_override('start={recipe: left}') == ('start', {'recipe': 'left'})
    with pytest.raises(MissionError, match='expected key.path=value'):
        parse_override('duration')
    with pytest.raises(MissionError, match="no list item 'k9'"):
        apply_overrides({'mission': {'robots': [{'name': 'k1'}]}}, {'robots.k9.start.x': 1})


@pytest.mark.parametrize('overrides, field', [
    ({'world.scenario': 'tunnle'}, 'mission.world.scenario'),
    ({'world.overrides.wind_sped': 1.0}, 'mission.world.overrides'),
    ({'formation': 'formations/inverted_v5.yaml'}, 'mission.formation'),
    ({'start': {'recipe': 'diagonal'}}, 'mission.start.recipe'),
    ({'start': {'recipee': 'left'}}, 'mission.start.recipee'),
])
def test_what_a_mission_pulls_in_is_checked_at_load(overrides, field):
    with pytest.raises(MissionError, match=field):
        load_mission('tunnel_line3', check_ports=False, overrides=overrides)


def test_start_recipe_places_the_formation_per_seed():
    mission = load_mission('tunnel_line3', check_ports=False,
                           overrides={'start': {'recipe': 'left', 'offset': 0.5}})
    a, b, again = (resolve_start(mission, s) for s in (1, 2, 1))
    ys = [r.start['y'] for r in a.robots]
    source_y = 1.9                                   # wind_tunnel source crosswind position
    assert min(ys) > source_y                        # 'left': the whole line is at +y
    assert sum(ys) / len(ys) == pytest.approx(source_y + 0.5, abs=0.1)
    assert [r.start for r in a.robots] == [r.start for r in again.robots]
    assert [r.start for r in a.robots] != [r.start for r in b.robots]
    assert resolve_start(load_mission('tunnel_line3', check_ports=False), 1).robots[0].start \
        == {'x': 0.7, 'y': 1.65, 'z': 0.0, 'yaw': 0.0}            # explicit poses stay


def test_the_graph_refuses_radio_models_it_does_not_simulate():
    from plume_bringup.launcher import graph_radio_problem
    assert graph_radio_problem(load_mission('tunnel_line3', check_ports=False)) == ''
    outage = load_mission('tunnel_line3', check_ports=False, overrides={
        'events': [{'t': 5.0, 'outage': 'radio', 'until': 9.0}]})
    assert 'mission.events[0]' in graph_radio_problem(outage)
    lossy = load_mission('tunnel_line3', check_ports=False, overrides={
        'world.overrides.radio_loss_probability': 0.2})
    assert 'loss' in graph_radio_problem(lossy)
    acoustic = load_mission('tunnel_line3', check_ports=False, overrides={
        'events': [{'t': 5.0, 'outage': 'acoustic', 'until': 9.0}]})
    assert graph_radio_problem(acoustic) == ''
