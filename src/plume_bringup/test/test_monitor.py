"""The launcher monitor: message bookkeeping around the end rule, and the graph side of events.

The end rule itself is tested in test_end_rule.py; here the monitor's state is fed directly
(no ROS graph), and one test runs its ``set_mode`` event against a real service.
"""

import pathlib
import types

import numpy as np
import pytest

pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from plume_bringup.end_rule import END_GRACE, REASON_REACHED  # noqa: E402
from plume_bringup.events import validate_events  # noqa: E402
from plume_bringup.mission import RobotSpec  # noqa: E402
from plume_bringup.monitor import MissionMonitor  # noqa: E402


def robot(name, role='tracer'):
    """A RobotSpec with defaults."""
    return RobotSpec(name=name, platform='khepera4', role=role, start={}, drivers={},
                     hardware={}, params={})


def point(x, y, z=0.0):
    """A geometry_msgs/Point stand-in."""
    return types.SimpleNamespace(x=x, y=y, z=z)


def info(flow=(-1.0, 0.0, 0.0), source=(13.7, 1.9, 0.0)):
    """A WorldInfo stand-in for the wind tunnel."""
    return types.SimpleNamespace(source_position=point(*source), mean_flow=point(*flow),
                                 arena_min=point(0.0, 0.0, 0.0),
                                 arena_max=point(14.5, 3.5, 1.6))


def monitor(robots, end=None, events=(), duration=300.0):
    """A monitor with its bookkeeping only (no rclpy)."""
    mission = types.SimpleNamespace(end=end or {}, events=validate_events(list(events)))
    m = MissionMonitor.__new__(MissionMonitor)
    m._reset(mission, robots, duration, True)
    m.started = True
    return m


@pytest.mark.parametrize('flow', [(-1.0, 0.0, 0.0), (0.0, 0.0, 0.0)])
def test_arrival_ends_the_mission_with_and_without_wind(flow):
    """The world info builds the end rule; crossing x_s - 0.1 ends it END_GRACE s later."""
    m = monitor([robot('k1'), robot('auv', 'follower')])
    assert m.end_reason() is None                        # no world info yet: no rule
    m._on_info(info(flow))
    m.positions = {'k1': np.array([11.7, 1.4, 0.0]), 'auv': np.array([5.0, 1.0, 0.0])}
    assert m.end_reason() is None
    m.positions['k1'] = np.array([13.65, 1.95, 0.0])
    m.sim_time = 30.0
    assert m.end_reason() is None and m.rule.arrival_time == 30.0
    m.sim_time = 30.0 + END_GRACE
    assert m.end_reason() == REASON_REACHED
    assert m.crosswind_error() == pytest.approx(0.05)
    summary = m.summary(REASON_REACHED, 10.0)
    assert summary['arrival_time'] == 30.0 and summary['real_time_factor'] == 3.1
    assert summary['centroid_distance_to_source'] == pytest.approx(np.hypot(0.05, 0.05))


def test_declaration_from_the_status_ends_it():
    m = monitor([robot('k1'), robot('k2')])
    m._on_info(info())
    m.positions = {'k1': np.array([5.0, 1.4, 0.0]), 'k2': np.array([5.0, 1.9, 0.0])}
    m._on_status('k2', types.SimpleNamespace(mode=2, source_declared=False))
    assert m.end_reason() is None
    m._on_status('k2', types.SimpleNamespace(mode=4, source_declared=True))
    assert m.end_reason() == 'source declared'
    assert m.summary('source declared', 1.0)['modes'] == {'k2': 'declared'}


def test_silence_event_drops_the_robot_and_hands_it_to_the_launcher():
    m = monitor([robot('k1'), robot('k2')], events=[{'t': 10.0, 'silence': 'k2'}])
    m._on_info(info())
    m.positions = {'k1': np.array([13.7, 1.9, 0.0]), 'k2': np.array([6.0, 1.9, 0.0])}
    m.sim_time = 9.9
    assert m.apply_events() == [] and m.end_reason() is None
    m.sim_time = 10.0
    assert m.apply_events() == ['k2'] and m.apply_events() == []
    assert m.end_reason() is None and m.rule.arrival_time == 10.0    # k1 alone: arrived
    assert m.summary('x', 1.0)['silenced'] == ['k2']
    assert 'mission.events[0]' in m.summary('x', 1.0)['events'][0]


def test_set_mode_event_calls_the_tracer_service_at_its_sim_time(ros_env, rclpy_context):
    """A set_mode event reaches /k1/tracer/set_mode once /clock passes its time, not before."""
    import rclpy
    from plume_bringup.testing import spin_until
    from plume_msgs.srv import SetMode
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock

    from plume_bringup.mission import Mission
    mission = Mission(path=pathlib.Path('m.yaml'), name='m', description='', seed=0,
                      duration=100.0, world={}, formation=None, params=[], end={},
                      record={}, robots=[robot('k1'), robot('k2')], raw={},
                      events=validate_events([{'t': 2.0, 'set_mode': 'windless'}]))
    node = rclpy.create_node('fake_tracers', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    requests = []

    def serve(name):
        def callback(request, response):
            requests.append((name, request.mode))
            response.success, response.message = name == 'k1', 'rejected for the test'
            return response
        return callback
    for name in ('k1', 'k2'):
        node.create_service(SetMode, f'/{name}/tracer/set_mode', serve(name))
    clock = node.create_publisher(Clock, '/clock', 10)
    m = MissionMonitor(mission, mission.robots, ros_env, 100.0)
    now = [1.5]                                           # s, the sim time /clock says
    try:
        def both():
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = int(now[0]), int(round(now[0] % 1 * 1e9))
            clock.publish(msg)
            m.spin_once(0.01)
            m.apply_events()
            executor.spin_once(timeout_sec=0.01)
            return m.sim_time == now[0] and all(c.service_is_ready()
                                                for c in m.mode_clients.values())
        assert spin_until(executor, both, 20.0)
        for _ in range(20):
            both()
        assert requests == [] and m.events.next_time == 2.0     # 1.5 s < 2.0 s: not yet
        now[0] = 2.0

        def answered():
            both()
            return len([e for e in m.events_applied if 'set' in e]) >= 2
        assert spin_until(executor, answered, 20.0), m.events_applied
        assert sorted(requests) == [('k1', 3), ('k2', 3)]
        assert any('k1 set to windless' in e for e in m.events_applied)
        assert any('k2 rejected set_mode windless' in e for e in m.events_applied)
    finally:
        m.close()
        node.destroy_node()
