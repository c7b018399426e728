"""The tracer node in its own process: topics in, cmd_vel / status / share out, SetMode."""

import math
import pathlib

import pytest

pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg')

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.mark.ros
def test_tracer_node_end_to_end(ros_env, rclpy_context, tmp_path):
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from plume_bringup.testing import spin_until, start_process, stop_process
    from plume_msgs.msg import (FormationShare, OdourReading, RangeBearing,
                                RangeBearingArray, TracerStatus, WindReading)
    from plume_msgs.srv import SetMode
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, qos_profile_sensor_data, ReliabilityPolicy

    proc = start_process(['-m', 'formation_control.tracer_node', '--ros-args',
                          '-r', '__ns:=/k2', '--params-file',
                          str(ROOT / 'config' / 'params' / 'tracer_tunnel.yaml'),
                          '-p', 'formation_file:=line3', '-p', 'control_period:=0.05'],
                         ros_env, str(tmp_path / 'tracer.log'))
    node = rclpy.create_node('tracer_test_driver', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    try:
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        share_qos = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)
        wind_pub = node.create_publisher(WindReading, '/k2/wind', qos_profile_sensor_data)
        odour_pub = node.create_publisher(OdourReading, '/k2/odour', qos_profile_sensor_data)
        range_pub = node.create_publisher(RangeBearingArray, '/k2/range_bearing',
                                          qos_profile_sensor_data)
        share_pub = node.create_publisher(FormationShare, '/formation/share', share_qos)
        statuses, twists, shares, stamps = [], [], [], []

        def on_command(msg):
            stamps.append((msg.header.stamp.sec, msg.header.stamp.nanosec))
            twists.append(msg.twist)
        node.create_subscription(TracerStatus, '/k2/tracer/status', statuses.append, reliable)
        node.create_subscription(TwistStamped, '/k2/cmd_vel', on_command, reliable)
        node.create_subscription(FormationShare, '/formation/share',
                                 lambda m: shares.append(m) if m.robot_id == 'k2' else None,
                                 share_qos)

        def feed():
            wind = WindReading(robot_id='k2', direction=0.0, speed=1.0)
            wind_pub.publish(wind)
            odour_pub.publish(OdourReading(robot_id='k2', value=300.0, baseline_ready=True))
            arr = RangeBearingArray(observer_id='k2')
            arr.measurements = [RangeBearing(neighbour_id='k1', range=0.5,
                                             bearing=math.pi / 2),
                                RangeBearing(neighbour_id='k3', range=0.5,
                                             bearing=-math.pi / 2)]
            range_pub.publish(arr)
            share_pub.publish(FormationShare(robot_id='k1', max_filtered_odour=2000.0,
                                             relayed_odour=math.nan))
            share_pub.publish(FormationShare(robot_id='k3', max_filtered_odour=100.0,
                                             relayed_odour=math.nan))

        timer = node.create_timer(0.05, feed)
        assert spin_until(executor, lambda: any(s.mode == TracerStatus.MODE_TRACING
                                                for s in statuses), timeout=30.0), \
            (tmp_path / 'tracer.log').read_text()
        assert spin_until(executor, lambda: any(t.linear.x > 0.0 for t in twists), 10.0)
        assert spin_until(executor, lambda: statuses[-1].mean_left == 2000.0, 10.0)
        # every command is stamped with its tick's control time (the status of that tick)
        ticks = {(s.header.stamp.sec, s.header.stamp.nanosec) for s in statuses}
        assert stamps[0] != (0, 0) and set(stamps[:5]) <= ticks
        last = statuses[-1]
        assert last.mode == TracerStatus.MODE_TRACING
        assert sorted(last.active_neighbours) == ['k1', 'k3']
        assert last.mean_left == pytest.approx(2000.0)
        assert last.mean_right == pytest.approx(100.0)
        # more odour on the left (k1): the robot turns left
        assert spin_until(executor, lambda: twists[-1].angular.z > 0.0, 5.0)
        # the broadcast carries the own max-filtered odour once the readings reached it
        # (the first shares may predate the first odour reading: wait, do not race)
        assert spin_until(executor, lambda: bool(shares)
                          and shares[-1].max_filtered_odour == pytest.approx(300.0), 10.0), \
            [s.max_filtered_odour for s in shares[-5:]]

        client = node.create_client(SetMode, '/k2/tracer/set_mode')
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetMode.Request(mode=TracerStatus.MODE_STOPPED))
        assert spin_until(executor, future.done, 10.0)
        assert future.result().success
        statuses.clear()
        twists.clear()
        assert spin_until(executor, lambda: any(s.mode == TracerStatus.MODE_STOPPED
                                                for s in statuses), 10.0)
        assert spin_until(executor, lambda: bool(twists) and twists[-1].linear.x == 0.0, 5.0)
        rejected = client.call_async(SetMode.Request(mode=TracerStatus.MODE_SOURCE_DECLARED))
        assert spin_until(executor, rejected.done, 10.0)
        assert not rejected.result().success
        node.destroy_timer(timer)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        assert stop_process(proc) in (0, -2, 130), (tmp_path / 'tracer.log').read_text()
