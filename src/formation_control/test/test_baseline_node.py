"""The baseline node in-process: wind, odour and wheel topics in, cmd_vel and status out."""

import math

import pytest

pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg')

WIND = 0.6          # rad, the wind comes from 0.6 rad to the left of the robot's heading


@pytest.mark.ros
def test_baseline_node_casts_then_turns_upwind_on_odour(rclpy_context):
    from geometry_msgs.msg import TwistStamped
    from plume_bringup.testing import spin_until
    from plume_msgs.msg import OdourReading, TracerStatus, WheelEncoders, WindReading
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from formation_control.baseline_node import BaselineNode
    from plume_common.qos import RELIABLE_QOS, SENSOR_QOS

    node = BaselineNode(namespace='/k1', context=rclpy_context, parameter_overrides=[
        Parameter('method', value='surge_cast'), Parameter('control_period', value=0.05),
        Parameter('lost_time', value=1.0), Parameter('seed', value=3)])
    driver = Node('baseline_test_driver', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    executor.add_node(driver)
    try:
        wind_pub = driver.create_publisher(WindReading, '/k1/wind', SENSOR_QOS)
        odour_pub = driver.create_publisher(OdourReading, '/k1/odour', SENSOR_QOS)
        wheel_pub = driver.create_publisher(WheelEncoders, '/k1/wheel_encoders', SENSOR_QOS)
        twists, statuses, commands = [], [], []

        def on_command(msg):
            commands.append(msg)
            twists.append(msg.twist)
        driver.create_subscription(TwistStamped, '/k1/cmd_vel', on_command, RELIABLE_QOS)
        driver.create_subscription(TracerStatus, '/k1/tracer/status', statuses.append,
                                   RELIABLE_QOS)
        assert spin_until(executor, lambda: all(p.get_subscription_count() >= 1 for p in
                                                (wind_pub, odour_pub, wheel_pub)), 10.0)
        feed = {'wind': True, 'odour': 0.0}

        def publish():
            if feed['wind']:
                wind_pub.publish(WindReading(robot_id='k1', direction=WIND, speed=1.0))
            odour_pub.publish(OdourReading(robot_id='k1', value=feed['odour'],
                                           baseline_ready=True))

        timer = driver.create_timer(0.02, publish)

        # no odour yet: plume finding, casting crosswind (90 deg off the wind, full turn)
        assert spin_until(executor, lambda: len(statuses) > 5, 10.0)
        assert statuses[-1].mode == TracerStatus.MODE_FINDING
        assert statuses[-1].robot_id == 'k1' and statuses[-1].header.stamp.sec > 0
        assert abs(twists[-1].angular.z) == pytest.approx(1.0)
        # the command carries its tick's control time (the status's stamp): the world paces on it
        ticks = {(s.header.stamp.sec, s.header.stamp.nanosec) for s in statuses}
        assert commands[0].header.frame_id == 'k1/base_link'
        assert {(c.header.stamp.sec, c.header.stamp.nanosec) for c in commands[:5]} <= ticks

        # odour above the threshold: surge upwind, turning left towards the wind at the limit
        feed['odour'] = 300.0
        assert spin_until(executor, lambda: statuses[-1].mode == TracerStatus.MODE_TRACING,
                          10.0), [s.mode for s in statuses[-5:]]
        assert spin_until(executor, lambda: bool(twists) and twists[-1].angular.z > 0.0, 5.0)
        twist = twists[-1]
        assert twist.angular.z == pytest.approx(1.0)                # 2.0 x 0.6 rad, limited
        assert twist.linear.x == pytest.approx(0.1 * math.cos(WIND), rel=1e-6)
        assert statuses[-1].max_filtered_odour == pytest.approx(300.0)
        assert statuses[-1].wind_direction == pytest.approx(WIND, abs=1e-9)

        # the wheels report a 0.6 rad turn on the spot and no new wind arrives: the dead-
        # reckoned robot now faces the remembered upwind heading and stops turning
        feed['wind'] = False
        seen = len(statuses)          # readings already sent are taken within a few cycles
        assert spin_until(executor, lambda: len(statuses) >= seen + 4, 5.0)
        axle = node.core.odometry.wheel_base
        for _ in range(6):
            wheel_pub.publish(WheelEncoders(left_increment=-0.05 * axle,
                                            right_increment=0.05 * axle, interval=0.1))
        twists.clear()
        assert spin_until(executor, lambda: bool(twists)
                          and abs(twists[-1].angular.z) < 1e-6, 10.0), \
            [t.angular.z for t in twists[-5:]]
        assert twists[-1].linear.x == pytest.approx(0.1)
        assert statuses[-1].mode == TracerStatus.MODE_TRACING
        driver.destroy_timer(timer)
    finally:
        executor.remove_node(driver)
        executor.remove_node(node)
        driver.destroy_node()
        node.destroy_node()


@pytest.mark.ros
def test_baseline_node_rejects_bad_parameters(rclpy_context):
    from rclpy.parameter import Parameter

    from formation_control.baseline_node import BaselineNode

    with pytest.raises(ValueError, match='method: unknown baseline'):
        BaselineNode(namespace='/k1', context=rclpy_context,
                     parameter_overrides=[Parameter('method', value='spiral')])
    node = BaselineNode(namespace='/k1', context=rclpy_context)
    try:
        # gains change at run time (validated), the behaviour needs a restart
        result = node.set_parameters([Parameter('speed', value=0.05)])[0]
        assert result.successful and node.core.params.speed == 0.05
        assert not node.set_parameters([Parameter('speed', value=-1.0)])[0].successful
        assert not node.set_parameters([Parameter('method', value='upwind')])[0].successful
        assert node.core.params.speed == 0.05 and node.core.method == 'surge_cast'
    finally:
        node.destroy_node()
