"""Fault injection into every controller input and the world's commands, in one process.

The tracer, a baseline, the follower, a lawnmower leader and the world node run in one
process on one executor; a probe publishes NaN, inf, negative, huge, wrong-length, stale,
future and foreign-id messages into their inputs, over and over until every reject has been
counted. Asserted: no callback raised (no ``exception_*`` count, every node still commanding),
every command the controllers published is finite, every reject reason expected is counted in
the node's counter and reported on ``/diagnostics``, and a foreign share left the parked
tracer parked. No sleeps: every wait is a condition with a deadline (spin_until).
"""

import math
import time

import pytest

pytestmark = pytest.mark.ros
pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

FUTURE, STALE = 100.0, -100.0     # s from the receiver's clock


def _stamp(node, offset=0.0):
    """A stamp ``offset`` s from ``node``'s clock (wall time here: no use_sim_time)."""
    from builtin_interfaces.msg import Time
    t = node.get_clock().now().nanoseconds * 1e-9 + offset
    return Time(sec=int(t), nanosec=int((t % 1.0) * 1e9))


def _all_finite(values):
    return all(math.isfinite(v) for v in values)


@pytest.fixture
def graph(rclpy_context):
    """The controllers and the world in one process, plus the probe node and its executor."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from formation_control.baseline_node import BaselineNode
    from formation_control.tracer_node import TracerNode
    from plume_sim.world_node import WorldNode
    from range_follower.follower_node import FollowerNode
    from range_follower.leader_node import LeaderNode

    def p(**values):
        return [Parameter(k, value=v) for k, v in values.items()]
    nodes = {
        'tracer': TracerNode(context=rclpy_context, namespace='k2', parameter_overrides=p(
            formation_file='line3', control_period=0.1)),
        'baseline': BaselineNode(context=rclpy_context, namespace='b1', parameter_overrides=p(
            method='surge_cast', control_period=0.1)),
        'follower': FollowerNode(context=rclpy_context, namespace='auv',
                                 parameter_overrides=p(odour_source='salinity')),
        'leader': LeaderNode(context=rclpy_context, namespace='leader_b',
                             parameter_overrides=p(leader_index=1, partner_id='leader_a')),
        'world': WorldNode(context=rclpy_context, parameter_overrides=p(
            scenario='webots', robots=['k1 khepera3 5 2 0 0', 'u1 unicycle 4 1 0 0'],
            real_time_factor=0.0, control_periods=['k1:0.1', 'u1:0.1'], sync_timeout=60.0)),
    }
    probe = rclpy.create_node('fault_probe', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    for node in [*nodes.values(), probe]:
        executor.add_node(node)
    try:
        yield nodes, probe, executor
    finally:
        executor.shutdown()
        for node in [*nodes.values(), probe]:
            node.destroy_node()


def test_no_message_crashes_or_poisons_a_controller(graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import Odometry
    from plume_bringup.testing import spin_until
    from plume_msgs.msg import (AcousticFrame, AcousticRange, CompassHeading, FormationShare,
                                OdourReading, RangeBearing, RangeBearingArray, SalinityReading,
                                SpeedHeadingReference, TracerStatus, WheelEncoders,
                                WindReading)
    from rclpy.qos import QoSProfile, qos_profile_sensor_data, ReliabilityPolicy
    from sensor_msgs.msg import NavSatFix

    nodes, probe, executor = graph
    tracer, baseline, follower, leader, world = (nodes[k] for k in (
        'tracer', 'baseline', 'follower', 'leader', 'world'))
    reliable = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    sensor = qos_profile_sensor_data
    pubs = {}

    def publish(msg_type, topic, msg, qos=reliable):
        if topic not in pubs:
            pubs[topic] = probe.create_publisher(msg_type, topic, qos)
        pubs[topic].publish(msg)

    # -- outputs: every command the controllers publish, and the diagnostics
    commands = {'k2': [], 'b1': [], 'auv': [], 'leader_b': []}
    statuses, diagnostics = [], {}
    for robot in ('k2', 'b1'):
        probe.create_subscription(TwistStamped, f'/{robot}/cmd_vel', lambda m, r=robot: (
            commands[r].append((m.twist.linear.x, m.twist.angular.z, m.twist.linear.z))),
            reliable)
    for robot in ('auv', 'leader_b'):
        probe.create_subscription(SpeedHeadingReference, f'/{robot}/reference',
                                  lambda m, r=robot: commands[r].append(
                                      (m.speed, m.heading, m.depth)), reliable)
    probe.create_subscription(TracerStatus, '/k2/tracer/status', statuses.append, reliable)

    def on_diagnostics(msg):
        for status in msg.status:
            diagnostics[status.name] = {kv.key: kv.value for kv in status.values}
    probe.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, reliable)

    def odom(x=0.0, y=0.0, z=0.0, w=1.0, surge=0.0, stamp_offset=0.0):
        msg = Odometry()
        msg.header.stamp = _stamp(probe, stamp_offset) if stamp_offset else msg.header.stamp
        msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
        msg.pose.pose.position.z = z
        msg.pose.pose.orientation.w = w
        msg.twist.twist.linear.x = surge
        return msg

    def share(robot_id, odour=10.0, ids=(), ranges=(), stamp_offset=0.0, x=0.0):
        msg = FormationShare(robot_id=robot_id, max_filtered_odour=odour,
                             neighbour_ids=list(ids), neighbour_ranges=list(ranges),
                             relayed_odour=math.nan, has_position=True)
        msg.position.x = x
        if stamp_offset:
            msg.header.stamp = _stamp(probe, stamp_offset)
        return msg

    def stamped(msg, offset):
        msg.header.stamp = _stamp(probe, offset)
        return msg

    def inject_tracer():
        ns = '/k2'
        for wind in (WindReading(direction=math.nan, speed=1.0),
                     WindReading(direction=0.0, speed=math.inf),
                     WindReading(direction=0.0, speed=-1.0),
                     stamped(WindReading(direction=0.0, speed=1.0), FUTURE)):
            publish(WindReading, f'{ns}/wind', wind, sensor)
        for odour in (OdourReading(value=math.inf, baseline_ready=True),
                      OdourReading(value=1e30, baseline_ready=True),
                      stamped(OdourReading(value=5.0, baseline_ready=True), STALE)):
            publish(OdourReading, f'{ns}/odour', odour, sensor)
        cycle = RangeBearingArray(observer_id='k2', measurements=[
            RangeBearing(neighbour_id='k1', range=0.5, bearing=1.0, elevation=math.inf),
            RangeBearing(neighbour_id='k1', range=-1.0, bearing=1.0),
            RangeBearing(neighbour_id='k3', range=1e30, bearing=1.0),
            RangeBearing(neighbour_id='x9', range=0.5, bearing=1.0)])
        publish(RangeBearingArray, f'{ns}/range_bearing', cycle, sensor)
        for _ in range(3):
            publish(WheelEncoders, f'{ns}/wheel_encoders',
                    WheelEncoders(left_increment=math.nan, right_increment=math.nan), sensor)
        publish(CompassHeading, f'{ns}/compass', CompassHeading(heading=math.inf), sensor)
        publish(NavSatFix, f'{ns}/gps/fix', NavSatFix(latitude=math.nan), sensor)
        publish(Odometry, f'{ns}/navigation/odom', odom(z=math.inf))
        for msg in (share('intruder', 1000.0), share('k1', 5.0, ('k2', 'k3'), (0.4,)),
                    share('k1', 1e30), share('k3', 5.0, stamp_offset=FUTURE)):
            publish(FormationShare, '/formation/share', msg, QoSProfile(
                depth=20, reliability=ReliabilityPolicy.RELIABLE))

    def inject_baseline():
        ns = '/b1'
        publish(WindReading, f'{ns}/wind', WindReading(direction=math.nan), sensor)
        publish(OdourReading, f'{ns}/odour', OdourReading(value=math.inf, baseline_ready=True),
                sensor)
        publish(WheelEncoders, f'{ns}/wheel_encoders',
                WheelEncoders(left_increment=math.inf, right_increment=0.0), sensor)
        publish(WindReading, f'{ns}/wind', stamped(WindReading(direction=0.0), STALE), sensor)

    def inject_follower():
        ns = '/auv'
        for msg in (AcousticRange(responder_id='leader_a', range=math.nan),
                    AcousticRange(responder_id='intruder', range=10.0),
                    AcousticRange(responder_id='leader_a', range=-5.0),
                    AcousticRange(responder_id='leader_b', range=10.0,
                                  has_crosswind_scale=True, crosswind_scale=math.nan),
                    stamped(AcousticRange(responder_id='leader_a', range=10.0), FUTURE)):
            publish(AcousticRange, f'{ns}/modem/range', msg)
        publish(Odometry, f'{ns}/navigation/odom', odom(w=math.nan))
        publish(SalinityReading, f'{ns}/salinity', SalinityReading(salinity=math.inf), sensor)
        publish(AcousticFrame, f'{ns}/modem/rx',
                AcousticFrame(source_id='intruder', kind=1, payload=[0, 0, 0, 0]))

    def inject_leader():
        ns = '/leader_b'
        publish(Odometry, f'{ns}/navigation/odom', odom(x=math.nan))
        publish(Odometry, f'{ns}/navigation/odom', odom(x=300.0, y=160.0))   # a valid pose
        publish(FormationShare, '/formation/share', share('leader_a', x=math.inf),
                QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE))
        publish(AcousticFrame, f'{ns}/modem/rx', AcousticFrame(kind=0, payload=[1]))

    def inject_world():
        from builtin_interfaces.msg import Time
        t = world.world.t
        future = TwistStamped()
        future.header.stamp = Time(sec=10 ** 6)
        publish(TwistStamped, '/k1/cmd_vel', future)
        for value in (math.nan, 1e30):
            bad = TwistStamped()
            bad.header.stamp = Time(sec=int(t), nanosec=int(round((t % 1.0) * 1e9)) % 10 ** 9)
            bad.twist.linear.x = value
            publish(TwistStamped, '/k1/cmd_vel', bad)
        if t > 0.1:
            stale = TwistStamped()
            stale.header.stamp = Time(nanosec=50_000_000)     # 0.05 s: an old tick
            publish(TwistStamped, '/k1/cmd_vel', stale)
        now = Time(sec=int(t), nanosec=int(round((t % 1.0) * 1e9)) % 10 ** 9)
        for reference in (SpeedHeadingReference(speed=math.inf, heading=0.0),
                          SpeedHeadingReference(speed=0.1, heading=1e30)):
            reference.header.stamp = now
            publish(SpeedHeadingReference, '/u1/reference', reference)
        future_reference = SpeedHeadingReference(speed=0.1)
        future_reference.header.stamp = Time(sec=10 ** 6)
        publish(SpeedHeadingReference, '/u1/reference', future_reference)

    expected = {
        tracer.rejects: {'wind_not_finite', 'wind_out_of_range', 'stamp_future',
                         'odour_not_finite', 'odour_out_of_range', 'stamp_stale',
                         'range_not_finite', 'range_out_of_range', 'range_foreign_id',
                         'wheels_not_finite', 'heading_not_finite', 'fix_not_finite',
                         'position_not_finite', 'share_foreign_id', 'share_length_mismatch',
                         'share_odour_out_of_range'},
        baseline.rejects: {'wind_not_finite', 'odour_not_finite', 'wheels_not_finite',
                           'stamp_stale'},
        follower.rejects: {'range_not_finite', 'range_foreign_id', 'range_out_of_range',
                           'reply_scale_invalid', 'stamp_future', 'heading_not_finite',
                           'salinity_not_finite', 'frame_foreign_id'},
        leader.rejects: {'position_not_finite', 'share_position_not_finite',
                         'payload_invalid'},
        world.rejects: {'stamp_future', 'command_not_finite', 'command_out_of_range',
                        'stamp_stale'},
    }

    def missing():
        return {name: sorted(reasons - set(counter.rejected))
                for counter, reasons in expected.items()
                for name in [next(k for k, n in nodes.items() if n.rejects is counter)]
                if reasons - set(counter.rejected)}

    last_injection = [-math.inf]

    def all_counted():
        # one batch per 0.2 s (wall): the executor runs one callback per spin, and the sensor
        # topics' queues are shallow (best effort, depth 5); no sleep, a condition wait
        now = time.monotonic()
        if now - last_injection[0] > 0.2:
            last_injection[0] = now
            inject_tracer()
            inject_baseline()
            inject_follower()
            inject_leader()
            inject_world()
        return not missing()

    assert spin_until(executor, lambda: world.count_subscribers('/k1/cmd_vel') > 0
                      and world.count_subscribers('/u1/reference') > 0, 10.0)
    assert spin_until(executor, lambda: world.world.t >= 0.1, 20.0)   # held at k1's tick
    assert spin_until(executor, all_counted, 60.0, step=0.02), missing()

    # nothing raised into the executor, and no reject slipped through as an exception
    for name, node in nodes.items():
        raised = [r for r in node.rejects.rejected if r.startswith('exception_')]
        assert not raised, (name, raised)
    # the future-stamped command neither moved the lockstep nor was applied
    witnessed = world.lockstep.stamps['k1']
    assert witnessed is None or witnessed <= world.world.t + world.world.dt
    assert _all_finite(world.world.pose('k1'))
    assert _all_finite(world.world.pose('u1'))
    assert world.lockstep.stamps['u1'] is not None and world.lockstep.stamps['u1'] < 1e5
    # the lockstep did not deadlock: commands with good stamps (bad values) still witness
    t0 = world.world.t
    assert spin_until(executor, lambda: all_counted() and world.world.t > t0 + 0.2, 20.0)
    # every controller kept commanding, and every command is finite
    assert spin_until(executor, lambda: all(len(c) >= 3 for c in commands.values()), 20.0), \
        {k: len(v) for k, v in commands.items()}
    for robot, sent in commands.items():
        assert all(_all_finite(c) for c in sent), (robot, [c for c in sent
                                                           if not _all_finite(c)][:3])
    # the foreign share (odour 1000) did not wake the parked tracer
    assert statuses and all(s.mode == TracerStatus.MODE_PARKED for s in statuses)
    assert all(math.isfinite(s.wind_direction) or math.isnan(s.wind_direction)
               for s in statuses)
    # the counts reach /diagnostics under each node's status name
    names = ('k2/tracer', 'b1/baseline', 'auv/follower', 'leader_b/leader', 'world')
    assert spin_until(executor, lambda: all(
        int(diagnostics.get(n, {}).get('rejected', 0)) > 0 for n in names), 20.0), diagnostics
    assert int(diagnostics['k2/tracer']['rejected_share_foreign_id']) > 0
    assert int(diagnostics['world']['rejected_stamp_future']) > 0
