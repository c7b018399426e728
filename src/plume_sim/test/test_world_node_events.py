"""World node in a child process applies the mission's world events at their sim time: a
scripted flow change on ground_truth/flow and a silenced robot that no longer obeys cmd_vel
(waits on topics with deadlines, never sleeps)."""

import pytest

pytestmark = pytest.mark.ros

pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

FLOW_AT = 2.0           # s, the scripted flow change
SILENCE_AT = 3.0        # s, k2 silenced

# a world set-up file (plume_sim.core.setup), as the launcher writes it from a mission
WORLD_SETUP = f"""
name: events_test
seed: 2
world: {{scenario: wind_tunnel, time_step: 0.032}}
robots:
  - {{name: k1, platform: khepera4, start: {{x: 1.0, y: 1.9, z: 0.0, yaw: 0.0}}}}
  - {{name: k2, platform: khepera4, start: {{x: 1.0, y: 1.0, z: 0.0, yaw: 0.0}}}}
events:
  - {{t: 1.0, set_mode: stopped}}
  - {{t: {FLOW_AT}, flow_direction: 1.5707963267948966, flow_speed: 0.5}}
  - {{t: {SILENCE_AT}, silence: k2}}
"""


def test_flow_change_and_silence_take_effect_at_their_time(ros_env, rclpy_context, tmp_path):
    import rclpy
    from geometry_msgs.msg import TwistStamped, Vector3Stamped
    from nav_msgs.msg import Odometry
    from plume_bringup.testing import spin_until, start_process, stop_process
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock

    setup = tmp_path / 'world.yaml'
    setup.write_text(WORLD_SETUP)
    log = tmp_path / 'world.log'
    proc = start_process(['-m', 'plume_sim.world_node', '--ros-args',
                          '-p', f'world_file:={setup}', '-p', 'real_time_factor:=2.0',
                          '-p', 'command_timeout:=0.0',
                          # hold t = 0 until the probe is up (its /clock subscription)
                          '-p', 'start_clock_subscribers:=1'], ros_env, str(log))
    node = rclpy.create_node('probe', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)

    def t_of(stamp):
        return stamp.sec + stamp.nanosec * 1e-9
    flows, odoms = [], []
    node.create_subscription(Vector3Stamped, 'k1/ground_truth/flow',
                             lambda m: flows.append((t_of(m.header.stamp), m.vector)),
                             qos_profile_sensor_data)
    node.create_subscription(Odometry, 'k2/ground_truth/odom',
                             lambda m: odoms.append((t_of(m.header.stamp),
                                                     m.pose.pose.position.x)), 100)
    cmd = node.create_publisher(TwistStamped, 'k2/cmd_vel', 10)
    node.create_subscription(Clock, '/clock', lambda m: None, 10)     # created last
    forward = TwistStamped()
    forward.twist.linear.x = 0.2

    def driving(until):
        def done():
            cmd.publish(forward)           # k2 is commanded forward the whole time
            return bool(odoms) and odoms[-1][0] >= until
        return done
    try:
        assert spin_until(executor, driving(SILENCE_AT + 2.0), 60.0), \
            log.read_text() if log.exists() else ''
        before = [v for t, v in flows if t < FLOW_AT - 1e-6]
        after = [v for t, v in flows if t > FLOW_AT + 0.05]
        assert before and after
        assert all(v.x == pytest.approx(-1.0) and v.y == pytest.approx(0.0) for v in before)
        assert all(v.x == pytest.approx(0.0, abs=1e-9) and v.y == pytest.approx(-0.5)
                   for v in after)                # from +y (pi/2) at 0.5 m/s: towards -y
        moving = [(t, x) for t, x in odoms if 1.0 < t < SILENCE_AT]
        assert moving[-1][1] - moving[0][1] > 0.1      # obeyed cmd_vel before the silence
        frozen = [x for t, x in odoms if t > SILENCE_AT + 0.2]
        assert len(frozen) > 5 and max(frozen) - min(frozen) < 0.01
        text = log.read_text()
        assert 'mission.events[1]' in text and 'k2 silenced' in text
        assert 'mission.events[0]' not in text             # set_mode is not the world's
    finally:
        executor.shutdown()
        node.destroy_node()
        code = stop_process(proc)
        assert code in (0, -2, 130), log.read_text()
