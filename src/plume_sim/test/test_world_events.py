"""World-side mission events: schema of the world actions, schedule, and what each changes."""

import math

import numpy as np
import pytest

from plume_sim.core.channels import KIND_DATA
from plume_sim.core.events import (apply_world_event, EventError, EventSchedule,
                                   flow_velocity, world_events)
from plume_sim.core.flow import GriddedFlow
from plume_sim.core.world import World

KHEPERAS = [{'name': f'k{i}', 'platform': 'khepera4',
             'start': {'x': 1.0 + 0.5 * i, 'y': 1.9, 'z': 0.0, 'yaw': 0.0}} for i in range(3)]
VEHICLES = [{'name': n, 'platform': 'medusa', 'start': {'x': x, 'y': 90.0, 'z': 0.0, 'yaw': 0.0}}
            for n, x in (('auv', 100.0), ('leader_a', 130.0), ('leader_b', 160.0))]


def tunnel(**overrides):
    """A wind-tunnel world (1 m/s laminar wind towards -x) with three Kheperas."""
    return World.from_config({'scenario': 'wind_tunnel', 'overrides': overrides}, KHEPERAS, 5)


def lagoon():
    """A lagoon world with three MEDUSA modems and a noise-free, lossless acoustic channel."""
    return World.from_config({'scenario': 'lagoon', 'overrides': {'acoustic': {
        'outlier_probability': 0.0, 'loss_probability': 0.0, 'range_noise_std': 0.0}}},
        VEHICLES, 5)


def apply(world, *raw):
    """Validate raw event entries against the world and apply them all now."""
    for event in world_events(list(raw), world):
        apply_world_event(world, event)


def heard(world, t0, t1, sender='leader_a'):
    """Send one data frame from ``sender`` at t0; return the receivers that got it by t1."""
    world.acoustic.send({'source_id': sender, 'kind': KIND_DATA, 'payload': b'x'}, t0)
    return sorted(f['receiver_id'] for f in world.acoustic.deliver(t1))


def test_flow_event_sets_the_mean_flow_from_its_direction():
    """flow_direction is where the flow comes FROM: pi/2 (from +y) blows towards -y."""
    world = tunnel()
    assert world.flow(np.zeros((1, 3)))[0] == pytest.approx([-1.0, 0.0, 0.0])
    apply(world, {'t': 0.0, 'flow_direction': math.pi / 2, 'flow_speed': 0.5})
    assert world.flow(np.zeros((1, 3)))[0] == pytest.approx([0.0, -0.5, 0.0], abs=1e-12)
    assert world.mean_flow == pytest.approx([0.0, -0.5, 0.0], abs=1e-12)
    assert world.info['mean_flow'] == pytest.approx([0.0, -0.5, 0.0], abs=1e-12)
    assert flow_velocity(0.0, 1.0) == pytest.approx([-1.0, 0.0, 0.0])   # the tunnel's wind


def test_flow_event_turns_the_plume():
    """Filaments released after a flow change drift along the new flow."""
    world = tunnel(plume_warmup=0.0)
    apply(world, {'t': 0.0, 'flow_direction': -math.pi / 2, 'flow_speed': 1.0})   # towards +y
    for _ in range(60):
        world.step()
    positions, _ = world.filaments()
    drift = positions.mean(axis=0) - world.source_position
    assert drift[1] > 0.5 and abs(drift[0]) < 0.2


def test_meandering_mean_follows_a_flow_event_and_gridded_is_refused():
    world = tunnel(flow_model='meandering')
    apply(world, {'t': 1.0, 'flow_direction': 0.0, 'flow_speed': 2.0})
    world.step()
    along = world.flow(np.array([[5.0, 1.9, 0.0]]))[0]
    assert along[0] < -1.0 and world.mean_flow == pytest.approx([-2.0, 0.0, 0.0])
    with pytest.raises(EventError, match=r'mission\.events\[0\]\.flow_speed'):
        world_events([{'t': 1.0, 'flow_direction': 0.0, 'flow_speed': 0.0}], world)
    world.flow_model = GriddedFlow(np.array([0.0, 20.0]), np.array([0.0, 5.0]),
                                   -np.ones((2, 2)), np.zeros((2, 2)))
    with pytest.raises(EventError, match=r'mission\.events\[0\].*cannot be scripted'):
        world_events([{'t': 1.0, 'flow_direction': 0.0, 'flow_speed': 1.0}], world)


def test_radio_loss_event_and_outage_window():
    world = tunnel()
    assert all(world.radio.transmit('k0', 'k1', 0.1 * i) for i in range(20))
    apply(world, {'t': 5.0, 'outage': 'radio', 'until': 7.0})
    assert world.radio.transmit('k0', 'k1', 4.99)
    assert not any(world.radio.transmit('k0', 'k1', t) for t in (5.0, 6.0, 6.99))
    assert world.radio.transmit('k1', 'k2', 7.0)                 # the window is [t, until)
    apply(world, {'t': 8.0, 'radio_loss_probability': 1.0})
    assert not any(world.radio.transmit('k0', 'k1', 8.0 + 0.1 * i) for i in range(20))
    apply(world, {'t': 9.0, 'radio_loss_probability': 0.0})
    assert world.radio.transmit('k0', 'k1', 9.0)


def test_a_radio_outage_leaves_the_loss_stream_as_it_was():
    """After the window, a lossy link loses exactly the frames it would have lost anyway."""
    a, b = tunnel(radio_loss_probability=0.5), tunnel(radio_loss_probability=0.5)
    apply(b, {'t': 1.0, 'outage': 'radio', 'until': 2.0})
    times = np.arange(0.0, 4.0, 0.05)
    got_a = [a.radio.transmit('k0', 'k1', t) for t in times]
    got_b = [b.radio.transmit('k0', 'k1', t) for t in times]
    after = times >= 2.0
    assert np.array_equal(np.array(got_a)[after], np.array(got_b)[after])
    assert not any(np.array(got_b)[(times >= 1.0) & ~after])


def test_acoustic_loss_outlier_and_outage_events():
    world = lagoon()
    assert heard(world, 0.0, 1.0) == ['auv', 'leader_b']
    apply(world, {'t': 1.0, 'acoustic_loss_probability': 1.0})
    assert heard(world, 1.0, 2.0) == []
    apply(world, {'t': 2.0, 'acoustic_loss_probability': 0.0},
          {'t': 3.0, 'outage': 'acoustic', 'until': 4.0})
    assert heard(world, 2.0, 2.9) == ['auv', 'leader_b']
    assert heard(world, 3.0, 3.9) == []                          # arrives inside the window
    assert world.acoustic.stats['outages'] == 2
    assert heard(world, 4.0, 4.9) == ['auv', 'leader_b']
    apply(world, {'t': 5.0, 'acoustic_outlier_probability': 1.0})
    world.acoustic.send({'source_id': 'leader_a', 'kind': KIND_DATA, 'payload': b'x'}, 5.0)
    late = world.acoustic.deliver(6.0)
    direct = 30.0 / 1500.0 + world.acoustic.duration(b'x')
    assert late and all(f['receive_stamp'] - 5.0 > direct + 1.9 / 1500.0 for f in late)


def test_silence_stops_the_vehicle_and_mutes_every_channel():
    world = tunnel()
    world.command_twist('k1', 0.1, 0.0)
    world.step()
    apply(world, {'t': 0.0, 'silence': 'k1'})
    world.command_twist('k1', 0.2, 0.5)                          # ignored from now on
    before = world.pose('k1')
    for _ in range(20):
        world.step()
    assert world.pose('k1') == pytest.approx(before, abs=1e-3)
    assert not world.line_of_sight('k0', 'k1') and not world.line_of_sight('k1', 'k2')
    assert not world.line_of_sight('k0', 'k2')                   # its body still occludes
    assert not world.radio.transmit('k0', 'k1', 1.0) and not world.radio.transmit('k1', 'k2', 1.0)
    assert world.radio.transmit('k0', 'k2', 1.0)
    marine = lagoon()
    apply(marine, {'t': 0.0, 'silence': 'leader_b'})
    assert heard(marine, 0.0, 1.0) == ['auv']
    assert heard(marine, 1.0, 2.0, sender='leader_b') == []


def test_medusa_silenced_holds_its_heading_at_rest():
    world = lagoon()
    world.command_reference('auv', 1.0, 0.0)
    for _ in range(100):
        world.step()
    apply(world, {'t': world.t, 'silence': 'auv'})
    world.command_reference('auv', 1.0, 1.0)
    for _ in range(1500):
        world.step()
    assert abs(world.body_velocity('auv')[0]) < 0.05
    assert abs(world.pose('auv')[3]) < 0.05


def test_world_events_skip_controller_actions_and_keep_the_mission_index():
    raw = [{'t': 3.0, 'set_mode': 'windless'}, {'t': 1.0, 'silence': 'k2'},
           {'t': 1.0, 'radio_loss_probability': 0.2}]
    events = world_events(raw, tunnel())
    assert [(e.index, e.action) for e in events] == [
        (1, 'silence'), (2, 'radio_loss_probability')]
    with pytest.raises(EventError, match=r'mission\.events\[0\]\.silence: no robot'):
        world_events([{'t': 1.0, 'silence': 'k9'}], tunnel())


def test_schedule_hands_out_each_event_once_in_time_order():
    raw = [{'t': 2.0, 'radio_loss_probability': 0.1}, {'t': 0.5, 'silence': 'k0'},
           {'t': 2.0, 'acoustic_loss_probability': 0.2}, {'t': 0.0, 'silence': 'k1'}]
    schedule = EventSchedule(world_events(raw))
    assert schedule.next_time == 0.0 and len(schedule) == 4
    assert [e.index for e in schedule.due(0.0)] == [3]
    assert schedule.due(0.49) == []
    assert [e.index for e in schedule.due(0.5)] == [1]
    assert schedule.due(1.99) == [] and schedule.next_time == 2.0
    assert [e.index for e in schedule.due(2.0 - 1e-12)] == [0, 2]   # equal times: file order
    assert schedule.due(100.0) == [] and schedule.next_time == math.inf
    assert [e.index for _, e in schedule.applied] == [3, 1, 0, 2]
