"""Follower and leader nodes in their own processes: topics in, references/requests out."""

import math
import pathlib

import pytest

pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg')

ROOT = pathlib.Path(__file__).resolve().parents[3]


def _odom(x, y, yaw, speed):
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.frame_id = 'map'
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(x), float(y)
    msg.pose.pose.orientation.z = math.sin(yaw / 2.0)
    msg.pose.pose.orientation.w = math.cos(yaw / 2.0)
    msg.twist.twist.linear.x = float(speed)
    return msg


@pytest.mark.ros
def test_follower_node_end_to_end(ros_env, rclpy_context, tmp_path):
    from plume_bringup.testing import spin_until, start_process, stop_process
    from plume_msgs.msg import (AcousticFrame, AcousticRange, FollowerStatus, SalinityReading,
                                SpeedHeadingReference)
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, qos_profile_sensor_data, ReliabilityPolicy

    from plume_common import payload as pl

    log = tmp_path / 'follower.log'
    proc = start_process(['-m', 'range_follower.follower_node', '--ros-args',
                          '-r', '__ns:=/auv', '--params-file',
                          str(ROOT / 'config' / 'params' / 'follower_full.yaml'),
                          '-p', 'odour_source:=salinity', '-p', 'robot_id:=auv'],
                         ros_env, str(log))
    import rclpy
    node = rclpy.create_node('follower_test_driver', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    try:
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        range_pub = node.create_publisher(AcousticRange, '/auv/modem/range', reliable)
        odom_pub = node.create_publisher(type(_odom(0, 0, 0, 0)), '/auv/navigation/odom',
                                         reliable)
        salinity_pub = node.create_publisher(SalinityReading, '/auv/salinity',
                                             qos_profile_sensor_data)
        requests, references, statuses = [], [], []
        node.create_subscription(AcousticFrame, '/auv/modem/tx', requests.append, reliable)
        node.create_subscription(SpeedHeadingReference, '/auv/reference', references.append,
                                 reliable)
        node.create_subscription(FollowerStatus, '/auv/follower/status', statuses.append,
                                 reliable)

        def feed():
            odom_pub.publish(_odom(0.0, 0.0, 0.3, 0.4))
            salinity_pub.publish(SalinityReading(robot_id='auv', salinity=34.0))

        node.create_timer(0.1, feed)
        # TDMA: requests alternate between the leaders and carry the freshness (24.1)
        assert spin_until(executor, lambda: len(requests) >= 2, timeout=30.0), log.read_text()
        destinations = {requests[0].destination_id, requests[1].destination_id}
        assert destinations == {'leader_a', 'leader_b'}
        assert requests[0].kind == AcousticFrame.KIND_RANGE_REQUEST
        decoded = pl.decode_request(bytes(requests[-1].payload))
        assert decoded.max_filtered_odour == pytest.approx(50.0 - 34.0, rel=1e-3)
        # not ready yet: stopped, holding the compass heading
        assert spin_until(executor, lambda: bool(references), 10.0)
        assert references[-1].speed == 0.0

        def ranges():
            for leader, z in (('leader_a', 13.0), ('leader_b', 15.0)):
                msg = AcousticRange(requester_id='auv', responder_id=leader, range=z,
                                    has_heading=True, responder_heading=0.5)
                msg.header.stamp = node.get_clock().now().to_msg()
                range_pub.publish(msg)

        node.create_timer(1.0, ranges)
        # epsilon = 1 m, delta = 2 m: speed ~ K_p^s = 0.2, heading 0.5 + pi/2 * 0.2
        assert spin_until(executor, lambda: bool(statuses) and statuses[-1].ranges_received
                          >= 2 and references[-1].speed > 0.0, 20.0), log.read_text()
        last = statuses[-1]
        assert last.common_mode_error == pytest.approx(1.0, abs=0.05)
        assert last.differential_mode_error == pytest.approx(2.0, abs=0.05)
        assert references[-1].speed == pytest.approx(0.2, abs=0.05)
        assert references[-1].heading == pytest.approx(0.5 + 0.1 * math.pi, abs=0.03)
        assert last.max_filtered_odour == pytest.approx(16.0)
    finally:
        node.destroy_node()
        assert stop_process(proc) in (0, -2, 130), log.read_text()


@pytest.mark.ros
def test_leader_node_end_to_end(ros_env, rclpy_context, tmp_path):
    from plume_bringup.testing import spin_until, start_process, stop_process
    from plume_msgs.msg import AcousticFrame, FormationShare, SpeedHeadingReference
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from plume_common import payload as pl

    log = tmp_path / 'leader.log'
    proc = start_process(['-m', 'range_follower.leader_node', '--ros-args',
                          '-r', '__ns:=/leader_b', '--params-file',
                          str(ROOT / 'config' / 'params' / 'follower_full.yaml'),
                          '-p', 'leader_index:=1', '-p', 'partner_id:=leader_a'],
                         ros_env, str(log))
    import rclpy
    node = rclpy.create_node('leader_test_driver', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    try:
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        share_qos = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)
        odom_pub = node.create_publisher(type(_odom(0, 0, 0, 0)), '/leader_b/navigation/odom',
                                         reliable)
        share_pub = node.create_publisher(FormationShare, '/formation/share', share_qos)
        references, replies, shares = [], [], []
        node.create_subscription(SpeedHeadingReference, '/leader_b/reference',
                                 references.append, reliable)
        node.create_subscription(AcousticFrame, '/leader_b/modem/tx', replies.append, reliable)
        node.create_subscription(FormationShare, '/formation/share',
                                 lambda m: shares.append(m) if m.robot_id == 'leader_b'
                                 else None, share_qos)

        def feed():
            # leader B starts 6.5 m left of the path start (300, 160) heading west: (300, 153.5)
            odom_pub.publish(_odom(300.0, 153.5, math.pi, 0.5))
            partner = FormationShare(robot_id='leader_a', has_position=True, heading=math.pi,
                                     relayed_odour=math.nan, max_filtered_odour=math.nan)
            partner.position.x, partner.position.y = 298.0, 166.5   # 2 m ahead of B
            share_pub.publish(partner)

        node.create_timer(0.1, feed)
        assert spin_until(executor, lambda: len(references) >= 5, 30.0), log.read_text()
        assert abs(math.remainder(references[-1].heading - math.pi, 2 * math.pi)) < 0.05
        # partner 2 m ahead along the path: catch up by k tanh(2)
        assert references[-1].speed == pytest.approx(0.5 + 0.2 * math.tanh(2.0), abs=0.02)
        assert spin_until(executor, lambda: bool(replies), 5.0)
        assert replies[-1].kind == AcousticFrame.KIND_RANGE_REPLY
        reply = pl.decode_reply(bytes(replies[-1].payload))
        assert reply.responder_address == 1
        assert abs(math.remainder(reply.heading - math.pi, 2 * math.pi)) <= pl.HEADING_STEP
        assert spin_until(executor, lambda: bool(shares), 5.0)
        assert shares[-1].has_position and shares[-1].position.x == pytest.approx(300.0)
    finally:
        node.destroy_node()
        assert stop_process(proc) in (0, -2, 130), log.read_text()


@pytest.mark.ros
def test_bad_parameter_names_the_field(rclpy_context):
    from rclpy.parameter import Parameter

    from range_follower.follower_node import FollowerNode
    with pytest.raises(ValueError, match='kp_speed'):
        FollowerNode(context=rclpy_context,
                     parameter_overrides=[Parameter('kp_speed', value=-1.0)])
    with pytest.raises(ValueError, match='odour_source'):
        FollowerNode(context=rclpy_context,
                     parameter_overrides=[Parameter('odour_source', value='smell')])


@pytest.mark.ros
@pytest.mark.parametrize('name', sorted(p.stem for p in (ROOT / 'config' / 'missions').glob(
    'marine_*.yaml')))
def test_marine_follower_relays_freshness_on_the_tracers_scale(name, tmp_path):
    """The AUV and the leaders compute the freshness c = S_max - S (24.1) with one S_max.

    Built from the mission's parameter files exactly as the launcher passes them. With the
    follower on S_max = 50 ppt and the tracers on 35, the follower relayed ~15 ppt outside
    the plume, (24.8) drove s_cw to its minimum in a second, the leaders turned up to 2.4 rad
    apart towards each other, and the follower's heading filter (11.2.3), fed both headings
    as samples of one psi_f, could lock onto a spinning estimate (ranges > 100 m in 60 s).
    """
    import rclpy
    import yaml

    from formation_control.tracer_node import TracerNode
    from plume_bringup.launcher import robot_parameters
    from plume_bringup.mission import load_mission
    from range_follower.follower_node import FollowerNode

    mission = load_mission(ROOT / 'config' / 'missions' / f'{name}.yaml', check_ports=False)

    def node_of(role, cls):
        robot = next(r for r in mission.robots if r.role == role)
        own = tmp_path / f'{robot.name}.yaml'
        own.write_text(yaml.safe_dump(robot_parameters(mission, robot, 1, tmp_path)))
        files = [arg for path in (*mission.params, own) for arg in ('--params-file', str(path))]
        context = rclpy.context.Context()
        rclpy.init(context=context, args=['--ros-args', '-r', f'__ns:=/{robot.name}', *files])
        try:
            node = cls(context=context)
            node.destroy_node()      # the parameters read at start-up stay on the object
            return node
        finally:
            rclpy.try_shutdown(context=context)

    follower = node_of('follower', FollowerNode)
    tracer = node_of('marine_leader', TracerNode)
    assert follower.odour_source == 'salinity'
    assert follower.salinity_bound == tracer.core.params.salinity_bound
