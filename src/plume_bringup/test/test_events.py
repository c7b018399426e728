"""Mission events: the full schema (errors name the field), the schedule, and a headless run's
application of both sides (world and controllers)."""

import math
import types

import numpy as np
import pytest

from plume_bringup.end_rule import EndRule, REASON_REACHED
from plume_bringup.events import (apply_event, controller_events, EventError, EventSchedule,
                                  mode_value, set_mode_targets, validate_events)
from plume_sim.core.world import World

ROLES = {'k1': 'tracer', 'k2': 'tracer', 'k3': 'tracer', 'auv': 'follower',
         'leader_a': 'marine_leader'}

GOOD = [
    {'t': 30.0, 'set_mode': 'windless'},
    {'t': 30.0, 'set_mode': 'finding', 'robot': 'k2'},
    {'t': 60.0, 'silence': 'k3'},
    {'t': 20, 'radio_loss_probability': 0.3},
    {'t': 20.0, 'acoustic_loss_probability': 1},
    {'t': 21.0, 'acoustic_outlier_probability': 0.5},
    {'t': 40.0, 'outage': 'acoustic', 'until': 55.0},
    {'t': 90.0, 'flow_direction': 0.5, 'flow_speed': 1.0},
]


def test_every_action_validates_and_normalises():
    roles = {k: v for k, v in ROLES.items() if k != 'leader_a'}
    events = validate_events(GOOD, roles)
    assert [e.action for e in events] == [
        'set_mode', 'set_mode', 'silence', 'radio_loss_probability',
        'acoustic_loss_probability', 'acoustic_outlier_probability', 'outage', 'flow']
    assert events[0].params == {'set_mode': 'windless', 'robot': None}
    assert events[3].t == 20.0 and isinstance(events[4].params['acoustic_loss_probability'],
                                              float)
    assert events[6].params == {'outage': 'acoustic', 'until': 55.0}
    assert [e.index for e in events] == list(range(len(GOOD)))
    assert validate_events(None) == [] and validate_events([]) == []


@pytest.mark.parametrize('entry, field, words', [
    ({'set_mode': 'tracing'}, 'mission.events[0].t', 'missing'),
    ({'t': -1.0, 'silence': 'k1'}, 'mission.events[0].t', '>= 0'),
    ({'t': 'soon', 'silence': 'k1'}, 'mission.events[0].t', 'number'),
    ({'t': 1.0}, 'mission.events[0]', 'no action'),
    ({'t': 1.0, 'silence': 'k1', 'set_mode': 'stopped'}, 'mission.events[0]',
     'more than one action'),
    ({'t': 1.0, 'silence': 'k1', 'until': 3.0}, 'mission.events[0].until',
     'not a field of a silence event'),
    ({'t': 5.0, 'outage': 'radio', 'until': 5.0}, 'mission.events[0].until', '> 5'),
    ({'t': 5.0, 'outage': 'radio'}, 'mission.events[0].until', 'missing'),
    ({'t': 5.0, 'outage': 'wifi', 'until': 6.0}, 'mission.events[0].outage', 'radio'),
    ({'t': 1.0, 'radio_loss_probability': 1.5}, 'mission.events[0].radio_loss_probability',
     '<= 1'),
    ({'t': 1.0, 'acoustic_loss_probability': True},
     'mission.events[0].acoustic_loss_probability', 'number'),
    ({'t': 1.0, 'flow_direction': 0.3}, 'mission.events[0].flow_speed', 'missing'),
    ({'t': 1.0, 'flow_direction': 0.3, 'flow_speed': -1.0}, 'mission.events[0].flow_speed',
     '>= 0'),
    ({'t': 1.0, 'set_mode': 'source_declared'}, 'mission.events[0].set_mode', 'one of'),
    ({'t': 1.0, 'set_mode': 'tracing', 'robot': 'auv'}, 'mission.events[0].robot',
     'not a tracer'),
    ({'t': 1.0, 'set_mode': 'windless', 'robot': 'leader_a'}, 'mission.events[0].set_mode',
     'marine leader'),
    ({'t': 1.0, 'silence': 'k9'}, 'mission.events[0].silence', 'no robot'),
    ({'t': 1.0, 'silence': 3}, 'mission.events[0].silence', 'robot name'),
    ('t=1 silence k1', 'mission.events[0]', 'mapping'),
])
def test_bad_events_name_the_field(entry, field, words):
    with pytest.raises(EventError) as error:
        validate_events([entry], ROLES)
    message = str(error.value)
    assert message.startswith(field) and words in message, message


def test_the_index_in_messages_is_the_entry_s():
    with pytest.raises(EventError, match=r'^mission\.events\[2\]\.t'):
        validate_events(GOOD[:2] + [{'t': -3, 'silence': 'k1'}], ROLES)
    with pytest.raises(EventError, match=r'^mission\.events: expected a list'):
        validate_events({'t': 1.0, 'silence': 'k1'})


def test_set_mode_without_robot_needs_a_tracer():
    with pytest.raises(EventError, match='no tracer'):
        validate_events([{'t': 1.0, 'set_mode': 'stopped'}], {'auv': 'follower'})


def test_schedule_takes_raw_entries_and_hands_them_out_in_order():
    schedule = EventSchedule(GOOD)
    assert schedule.due(19.99) == []
    assert [e.index for e in schedule.due(20.0)] == [3, 4]
    assert [e.index for e in schedule.due(30.0)] == [5, 0, 1]
    assert [e.action for e in schedule.due(1e9)] == ['outage', 'silence', 'flow']
    assert schedule.due(1e9) == []
    with pytest.raises(EventError):
        EventSchedule([{'t': 1.0}])


def test_controller_side_helpers():
    events = validate_events(GOOD)
    assert [e.action for e in controller_events(events)] == ['set_mode', 'set_mode', 'silence']
    assert set_mode_targets(events[0], ['k1', 'k2', 'k3'], {'k3'}) == ['k1', 'k2']
    assert set_mode_targets(events[1], ['k1', 'k2', 'k3']) == ['k2']
    assert set_mode_targets(events[1], ['k1', 'k2'], {'k2'}) == []
    assert [mode_value(m) for m in ('parked', 'finding', 'tracing', 'windless', 'stopped')] \
        == [0, 1, 2, 3, 5]                                 # plume_msgs TracerStatus.MODE_*


class FakeTracer:
    """A controller that records set_mode calls and rejects 'finding'."""

    def __init__(self):
        self.modes = []

    def set_mode(self, mode):
        if mode == 1:
            return False, 'finding needs a finding formation'
        self.modes.append(mode)
        return True, 'ok'


def headless_run():
    """A minimal headless run: world, end rule and three tracer stacks."""
    robots = [{'name': n, 'platform': 'khepera4', 'start': {'x': 13.7, 'y': 1.9 + d}}
              for n, d in (('k1', -0.3), ('k2', 0.3), ('k3', 0.0))]
    world = World.from_config({'scenario': 'wind_tunnel'}, robots, 1)
    stacks = [types.SimpleNamespace(name=r['name'], spec=types.SimpleNamespace(role='tracer'),
                                    silent=False, controller=FakeTracer()) for r in robots]
    rule = EndRule({}, 100.0, world.source_position, world.mean_flow, ['k1', 'k2', 'k3'])
    return types.SimpleNamespace(world=world, end_rule=rule, stacks=stacks)


def test_apply_event_switches_modes_silences_and_reaches_the_world():
    run = headless_run()
    events = validate_events([{'t': 1.0, 'silence': 'k3'},
                              {'t': 2.0, 'set_mode': 'windless'},
                              {'t': 3.0, 'set_mode': 'finding', 'robot': 'k1'},
                              {'t': 4.0, 'flow_direction': math.pi, 'flow_speed': 0.5}])
    assert apply_event(events[0], run, 1.0) == '1.00 s: k3 silenced'
    assert run.stacks[2].silent and 'k3' in run.world.silenced and 'k3' in run.end_rule.dropped
    apply_event(events[1], run)
    assert [s.controller.modes for s in run.stacks] == [[3], [3], []]
    # a rejected switch is reported and the run goes on, as the node's service answers
    assert 'k1 rejected it' in apply_event(events[2], run)
    assert run.stacks[0].controller.modes == [3]
    apply_event(events[3], run)
    assert run.world.mean_flow == pytest.approx([0.5, 0.0, 0.0])
    positions = {s.name: run.world.pose(s.name)[:3] for s in run.stacks}
    positions['k3'] = np.array([2.0, 1.9, 0.0])              # left behind: not a member now
    assert run.end_rule.update(5.0, positions) is None and run.end_rule.arrival_time == 5.0
    assert run.end_rule.update(6.0, positions) == REASON_REACHED
