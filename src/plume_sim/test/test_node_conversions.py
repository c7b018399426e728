"""Message builders of the world node (plume_sim.conversions; no processes, no DDS)."""

import math

import numpy as np
import pytest

pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from plume_sim.conversions import (acoustic_frame_msg, filament_msg,  # noqa: E402
                                   flow_msg, from_time_msg, line_of_sight_msg, marker_msg,
                                   odometry_msg, odour_truth_msgs, salinity_msg, to_time_msg,
                                   wheel_encoders_msg, world_info_msg)
from plume_sim.core.world import World  # noqa: E402


def _world():
    robots = [{'name': 'k1', 'platform': 'khepera4', 'start': {'x': 1.0, 'y': 1.9, 'yaw': 0.5}}]
    world = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=2)
    world.command_twist('k1', 0.1, 0.2)
    for _ in range(50):
        world.step()
    return world


def test_time_conversion_round_trips():
    """Seconds <-> builtin_interfaces/Time, including the nanosecond carry."""
    for t in (0.0, 0.032, 1.999999999, 12345.6789):
        assert from_time_msg(to_time_msg(t)) == pytest.approx(t, abs=1e-9)
    stamp = to_time_msg(1.9999999999)
    assert stamp.nanosec < 1_000_000_000


def test_odometry_filaments_info_markers():
    """Odometry: pose in map with the yaw quaternion, twist in base_link; snapshot arrays."""
    world = _world()
    stamp = to_time_msg(world.t)
    odom = odometry_msg(world, 'k1', stamp)
    yaw = world.pose('k1')[3]
    q = odom.pose.pose.orientation
    assert 2 * math.atan2(q.z, q.w) == pytest.approx(yaw)
    assert odom.twist.twist.linear.x == pytest.approx(0.1, abs=1e-3)
    assert odom.twist.twist.angular.z == pytest.approx(0.2)
    fil = filament_msg(world, stamp)
    pos, width = world.filaments()
    np.testing.assert_array_equal(np.asarray(fil.x), pos[:, 0])
    np.testing.assert_array_equal(np.asarray(fil.width), width)
    info = world_info_msg(world, 'mission_x', stamp)
    assert info.scenario == 'mission_x' and list(info.robot_ids) == ['k1']
    assert info.source_position.y == pytest.approx(1.9)
    markers = {m.ns: m for m in marker_msg(world, stamp).markers}
    assert len(markers['arena'].points) == 24 and len(markers['filaments'].points) > 0
    reading = salinity_msg('auv', 34.5, -0.5, stamp)
    assert reading.depth == 0.5 and reading.salinity == 34.5


def test_odour_truth_is_the_worlds_concentration_at_the_odour_sensor():
    """One odour path: the message carries World.odour_concentration at the sensor point."""
    robots = [{'name': 'k1', 'platform': 'khepera3', 'start': {'x': 13.2, 'y': 1.9},
               'options': {'odour_sensor_height': 0.05}},
              {'name': 'k2', 'platform': 'khepera3', 'start': {'x': 13.0, 'y': 1.85}}]
    world = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=3)
    for _ in range(60):
        world.step()
    msgs = odour_truth_msgs(world, ['k1', 'k2'], to_time_msg(world.t))
    expected = world.concentration(np.array([world.pose('k1')[:3] + (0, 0, 0.05),
                                             world.pose('k2')[:3]]))
    assert [m.robot_id for m in msgs] == ['k1', 'k2']
    assert [m.concentration for m in msgs] == list(expected)
    assert max(expected) > 0.0
    assert msgs[0].sensor_position.z == pytest.approx(0.05)
    assert from_time_msg(msgs[1].header.stamp) == pytest.approx(world.t)


def test_line_of_sight_is_the_worlds_cylinder_occlusion():
    """A robot behind another (within its radius, below its height) is not visible."""
    robots = [{'name': n, 'platform': 'khepera3', 'start': {'x': x, 'y': y}}
              for n, x, y in (('k1', 0.0, 0.0), ('k2', 1.0, 0.0), ('k3', 0.0, 2.0),
                              ('k4', 3.0, 0.06))]
    world = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=1)
    msg = line_of_sight_msg(world, 'k1', to_time_msg(0.0))
    assert msg.observer_id == 'k1' and list(msg.robot_ids) == ['k2', 'k3', 'k4']
    assert list(msg.visible) == [True, True, False]
    assert list(line_of_sight_msg(world, 'k4', to_time_msg(0.0)).visible) == [False, True, True]


def test_flow_wheels_and_acoustic_frames():
    """Flow truth in map, wheel increments with their interval, delivered acoustic frames."""
    stamp = to_time_msg(1.5)
    flow = flow_msg(np.array([-1.0, 0.25, 0.0]), stamp)
    assert flow.header.frame_id == 'map' and flow.vector.y == 0.25
    wheels = wheel_encoders_msg('k1', (0.01, 0.02), 0.096, stamp)
    assert wheels.header.frame_id == 'k1/base_link'
    assert (wheels.left_increment, wheels.right_increment, wheels.interval) == (
        0.01, 0.02, 0.096)
    frame = acoustic_frame_msg({'receiver_id': 'm2', 'source_id': 'm1', 'destination_id': '',
                                'kind': 1, 'payload': b'\x05', 'send_stamp': 1.0,
                                'receive_stamp': 1.25})
    assert frame.header.frame_id == 'm2/modem' and bytes(frame.payload) == b'\x05'
    assert from_time_msg(frame.header.stamp) == from_time_msg(frame.receive_stamp) == 1.25
    assert from_time_msg(frame.send_stamp) == 1.0


def test_tf_frames_and_formation_edges():
    """/tf_static: map -> odom (identity) and the sensor frames; /tf: the true pose in odom;
    the formation edges drawn between the robots, every marker in map."""
    from plume_common import frames
    from plume_sim.conversions import tf_msg, tf_static_msg
    robots = [{'name': n, 'platform': 'khepera4', 'start': {'x': 1.0 + i, 'y': 1.9}}
              for i, n in enumerate(('k1', 'k2'))]
    world = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=2)
    stamp = to_time_msg(world.t)
    static = {t.child_frame_id: t for t in tf_static_msg(world, stamp).transforms}
    assert static['k1/odom'].header.frame_id == 'map'
    assert static['k1/odom'].transform.rotation.w == 1.0
    assert {f'k2/{name}' for name in frames.SENSOR_FRAMES} <= set(static)
    odour = static['k1/odour_sensor'].transform.translation
    assert odour.z == pytest.approx(world.odour_sensor_heights['k1'])
    moving = {t.child_frame_id: t for t in tf_msg(world, stamp).transforms}
    assert moving['k2/base_link'].header.frame_id == 'k2/odom'
    assert moving['k2/base_link'].transform.translation.x == pytest.approx(2.0)
    parents = {c: t.header.frame_id for c, t in {**static, **moving}.items()}
    assert frames.frame_problems(parents, ['k1/modem', 'k2/base_link', 'map']) == []
    markers = marker_msg(world, stamp, edges=[('k1', 'k2'), ('k1', 'ghost')])
    graph = [m for m in markers.markers if m.ns == 'formation']
    assert len(graph) == 1 and len(graph[0].points) == 2        # the ghost edge is skipped
    assert {m.header.frame_id for m in markers.markers} == {'map'}
