"""World node in a child process: /clock and odometry at the expected sim rates, commands,
latched world info, filaments, odour and line-of-sight truth and acoustic frames (waits on
topics, never sleeps)."""

import math

import pytest

pytestmark = pytest.mark.ros

# The message package comes from the colcon install space: run through tools/with_env.sh.
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

# a world set-up file (plume_sim.core.setup), as the launcher writes it
WORLD_SETUP = """
name: node_test
seed: 3
world: {scenario: wind_tunnel, time_step: 0.032,
        overrides: {acoustic: {outlier_probability: 0.0, loss_probability: 0.0}}}
robots:
  - {name: k1, platform: khepera4, start: {x: 1.0, y: 1.9, z: 0.0, yaw: 0.0}}
  - {name: k2, platform: khepera4, start: {x: 1.0, y: 1.4, z: 0.0, yaw: 0.0}}
  - {name: m1, platform: medusa, start: {x: 5.0, y: 1.0, z: 0.0, yaw: 0.0}}
  - {name: m2, platform: medusa, start: {x: 8.0, y: 1.0, z: 0.0, yaw: 0.0}}
events: []
"""


@pytest.fixture
def world_process(ros_env, tmp_path):
    """Start the world node (real-time factor 2) on a 4-robot world set-up."""
    from plume_bringup.testing import start_process, stop_process
    setup = tmp_path / 'world.yaml'
    setup.write_text(WORLD_SETUP)
    proc = start_process(['-m', 'plume_sim.world_node', '--ros-args',
                          '-p', f'world_file:={setup}', '-p', 'real_time_factor:=2.0',
                          '-p', 'command_timeout:=0.0'],
                         ros_env, str(tmp_path / 'world.log'))
    yield proc
    code = stop_process(proc)
    assert code in (0, -2, 130), (tmp_path / 'world.log').read_text()


def test_clock_odometry_rates_commands_and_info(world_process, rclpy_context, tmp_path):
    """/clock every 32 ms, odometry at 10 Hz of sim time, cmd_vel moves k1, info latched."""
    import rclpy
    from geometry_msgs.msg import TwistStamped, Vector3Stamped
    from nav_msgs.msg import Odometry
    from plume_bringup.testing import spin_until
    from plume_msgs.msg import (AcousticFrame, FilamentArray, LineOfSight, OdourConcentration,
                                WheelEncoders, WorldInfo)
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import (DurabilityPolicy, QoSProfile, ReliabilityPolicy,
                           qos_profile_sensor_data)
    from rosgraph_msgs.msg import Clock

    node = rclpy.create_node('probe', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    clocks, odoms, wheels, infos, filaments, frames = [], [], [], [], [], []

    def t_of(stamp):
        return stamp.sec + stamp.nanosec * 1e-9
    # deep queues: a busy test process must not drop samples (the rates are what we check)
    node.create_subscription(Clock, '/clock', lambda m: clocks.append(t_of(m.clock)), 500)
    node.create_subscription(Odometry, 'k1/ground_truth/odom', odoms.append, 100)
    flows = []
    node.create_subscription(Vector3Stamped, 'k1/ground_truth/flow', flows.append,
                             qos_profile_sensor_data)
    node.create_subscription(WheelEncoders, 'k1/wheel_encoders', wheels.append,
                             qos_profile_sensor_data)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(WorldInfo, 'world/info', infos.append, latched)
    node.create_subscription(FilamentArray, 'world/filaments', filaments.append, 1)
    node.create_subscription(AcousticFrame, 'world/acoustic_rx', frames.append, 50)
    odours, sights = [], []
    node.create_subscription(OdourConcentration, 'k1/ground_truth/odour', odours.append, 500)
    node.create_subscription(LineOfSight, 'k1/ground_truth/line_of_sight', sights.append, 100)
    cmd = node.create_publisher(TwistStamped, 'k1/cmd_vel', 10)
    tx = node.create_publisher(AcousticFrame, 'world/acoustic_tx', 50)
    try:
        assert spin_until(executor, lambda: len(clocks) > 5 and infos, 30.0), \
            (tmp_path / 'world.log').read_text() if (tmp_path / 'world.log').exists() else ''
        info = infos[0]
        assert info.scenario == 'node_test' and info.seed == 3
        assert list(info.robot_ids) == ['k1', 'k2', 'm1', 'm2']
        assert info.time_step == pytest.approx(0.032)
        assert info.mean_flow.x == pytest.approx(-1.0)
        # command k1 forward, then collect ~4 s of sim time
        twist = TwistStamped()
        twist.twist.linear.x = 0.1
        start_clock = clocks[-1]
        for _ in range(3):
            cmd.publish(twist)
            spin_until(executor, lambda: False, 0.05)
        frame = AcousticFrame(source_id='m1', destination_id='m2', kind=0, payload=[1, 2])
        sent_at = clocks[-1]                 # the modem's clock: the world may be ahead
        frame.send_stamp.sec = int(sent_at)
        frame.send_stamp.nanosec = int(round((sent_at - int(sent_at)) * 1e9))
        tx.publish(frame)
        n0 = len(odoms)
        assert spin_until(executor, lambda: clocks[-1] > start_clock + 5.0, 30.0)
        window = [t for t in clocks if t > start_clock + 0.5]
        steps = [b - a for a, b in zip(window, window[1:])]
        # reliable /clock: one message per 32 ms step (allow a rare drop)
        assert sorted(steps)[len(steps) // 2] == pytest.approx(0.032, abs=1e-6)
        assert len(window) >= 0.9 * (window[-1] - window[0]) / 0.032
        stamps = [t_of(m.header.stamp) for m in odoms[n0:]]
        span = stamps[-1] - stamps[0]
        rate = (len(stamps) - 1) / span
        assert rate == pytest.approx(10.0, rel=0.1)           # odometry_period 0.1 s of sim
        last = odoms[-1]
        assert last.header.frame_id == 'map' and last.child_frame_id == 'k1/base_link'
        assert last.pose.pose.position.x > 1.2                 # moved forward at 0.1 m/s
        assert last.twist.twist.linear.x == pytest.approx(0.1, abs=1e-6)
        assert wheels and wheels[-1].interval == pytest.approx(0.096, abs=0.04)
        assert flows and flows[-1].vector.x == pytest.approx(-1.0)
        assert filaments and len(filaments[-1].x) == len(filaments[-1].width) > 10
        assert filaments[-1].molecules_per_filament == pytest.approx(8.3e9)
        # odour truth after every step, at the odour sensor (height 0: the odometry position)
        odour_stamps = [t_of(m.header.stamp) for m in odours if t_of(m.header.stamp) >
                        start_clock + 0.5]
        gaps = [b - a for a, b in zip(odour_stamps, odour_stamps[1:])]
        assert sorted(gaps)[len(gaps) // 2] == pytest.approx(0.032, abs=1e-6)
        at_odom = {t_of(m.header.stamp): m.pose.pose.position for m in odoms}
        matched = [(m, at_odom[t_of(m.header.stamp)]) for m in odours
                   if t_of(m.header.stamp) in at_odom]
        assert len(matched) > 20
        for m, p in matched:
            assert m.robot_id == 'k1' and m.header.frame_id == 'map'
            assert (m.sensor_position.x, m.sensor_position.y, m.sensor_position.z) == (
                p.x, p.y, p.z)
            assert m.concentration >= 0.0
        # line of sight with the odometry, to every other robot (the MEDUSAs drift with the
        # tunnel's flow and may pass between the Kheperas: the geometry is tested on its own)
        sight_stamps = {t_of(m.header.stamp) for m in sights} & set(stamps)
        assert len(sight_stamps) >= 0.9 * len(stamps)          # one with every odometry
        for m in sights:
            assert m.observer_id == 'k1' and list(m.robot_ids) == ['k2', 'm1', 'm2']
            assert len(m.visible) == 3 and all(isinstance(v, bool) for v in m.visible)
        # the range request reached m2 with time of flight ~3 m / 1500 m/s and the medium's
        # transponder answered after the reply latency
        heard = [f for f in frames if f.header.frame_id == 'm2/modem' and f.kind == 0]
        assert len(heard) == 1 and bytes(heard[0].payload) == b'\x01\x02'
        assert t_of(heard[0].send_stamp) == pytest.approx(sent_at, abs=1e-6)
        flight = t_of(heard[0].receive_stamp) - t_of(heard[0].send_stamp)
        assert flight == pytest.approx(3.0 / 1500.0 + 0.05, abs=0.002)
        assert spin_until(executor, lambda: any(f.kind == 1 and f.header.frame_id == 'm1/modem'
                                                for f in frames), 10.0)
        assert math.isfinite(t_of(frames[-1].receive_stamp))
        # run-time parameter changes: the real-time factor may change, the step may not
        from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
        from rcl_interfaces.srv import SetParameters
        client = node.create_client(SetParameters, 'world/set_parameters')
        assert client.wait_for_service(timeout_sec=10.0)

        def set_param(name, value):
            request = SetParameters.Request(parameters=[Parameter(
                name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                double_value=value))])
            future = client.call_async(request)
            assert spin_until(executor, future.done, 10.0)
            return future.result().results[0]
        assert not set_param('time_step', 0.01).successful
        assert not set_param('real_time_factor', -1.0).successful
        assert set_param('real_time_factor', 4.0).successful
    finally:
        executor.shutdown()
        node.destroy_node()


def test_lockstep_waits_for_the_commanding_robot(ros_env, rclpy_context, tmp_path):
    """At real-time factor 0 the world runs at most sync_lead ahead of k1's stamped commands."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from plume_bringup.testing import spin_until, start_process, stop_process
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock

    proc = start_process(['-m', 'plume_sim.world_node', '--ros-args',
                          '-p', 'scenario:=webots', '-p', 'robots:=["k1 khepera3 5 2 0 0"]',
                          '-p', 'real_time_factor:=0.0', '-p', 'sync_lead:=0.25',
                          '-p', 'sync_timeout:=20.0'], ros_env, str(tmp_path / 'world.log'))
    node = rclpy.create_node('controller', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    clocks = []
    commanding = [True]
    cmd = node.create_publisher(TwistStamped, 'k1/cmd_vel', 10)
    next_cycle = [0.0]
    last_command = [0.0]

    def control_cycle(clock_msg):
        command = TwistStamped()          # the command is the witness: its stamp paces
        command.header.stamp = clock_msg
        cmd.publish(command)

    lead = max(0.25, 1.5 * 0.128 + 2 * 0.032)     # the probe's period is 4 steps, 0.128 s
    in_step = [0]                                 # consecutive clocks within the lead

    def on_clock(msg):
        t = msg.clock.sec + msg.clock.nanosec * 1e-9
        clocks.append(t)
        in_step[0] = in_step[0] + 1 if t <= last_command[0] + lead + 0.032 + 1e-6 else 0
        if commanding[0] and t + 1e-9 >= next_cycle[0]:       # a 10 Hz controller
            next_cycle[0] = t + 0.1
            last_command[0] = t
            control_cycle(msg.clock)
    node.create_subscription(Clock, '/clock', on_clock, 10)
    try:
        assert spin_until(executor, lambda: clocks and clocks[-1] > 3.0, 60.0), \
            (tmp_path / 'world.log').read_text()
        # Until the world has discovered the controller it runs free (and the probe then has a
        # backlog of clocks): wait until 60 clocks in a row are within the lead of the probe's
        # last command, i.e. the two run in lockstep, before stopping the controller.
        log = tmp_path / 'world.log'
        assert spin_until(executor, lambda: 'controller of k1 found' in log.read_text(), 30.0)
        assert spin_until(executor, lambda: in_step[0] >= 60, 60.0)
        commanding[0] = False
        t_stop = last_command[0]
        # without the controller the world stops one lead after its last stamp: the lead is
        # max(sync_lead, 1.5 period + 2 dt)
        spin_until(executor, lambda: clocks[-1] > t_stop + 1.0, 3.0)
        assert t_stop + 0.2 <= clocks[-1] <= t_stop + lead + 0.032 + 1e-6, \
            (t_stop, clocks[-1], (tmp_path / 'world.log').read_text())
        commanding[0] = True                 # the controller catches up: command at once
        next_cycle[0] = clocks[-1] + 0.1
        last = Clock().clock
        last.sec, last.nanosec = int(clocks[-1]), int(round((clocks[-1] % 1) * 1e9)) % 10 ** 9
        control_cycle(last)
        assert spin_until(executor, lambda: clocks[-1] > t_stop + 2.0, 30.0), \
            (clocks[-5:], t_stop, (tmp_path / 'world.log').read_text())
        # the late-joining controller was picked up without a lockstep timeout
        assert 'within' not in (tmp_path / 'world.log').read_text()      # no sync timeout
    finally:
        executor.shutdown()
        node.destroy_node()
        stop_process(proc)


def test_marine_world_publishes_salinity_and_navigation(ros_env, rclpy_context, tmp_path):
    """Freshwater scenario: a MEDUSA follows its reference; salinity truth and nav odom flow."""
    import rclpy
    from nav_msgs.msg import Odometry
    from plume_bringup.testing import spin_until, start_process, stop_process
    from plume_msgs.msg import SalinityReading, SpeedHeadingReference
    from rclpy.executors import SingleThreadedExecutor

    proc = start_process(['-m', 'plume_sim.world_node', '--ros-args',
                          '-p', 'scenario:=freshwater_plume', '-p', 'seed:=4',
                          '-p', 'robots:=["auv medusa 60 20 0 0"]',
                          '-p', 'real_time_factor:=4.0'], ros_env, str(tmp_path / 'world.log'))
    node = rclpy.create_node('marine_probe', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    salinity, nav = [], []
    node.create_subscription(SalinityReading, 'auv/ground_truth/salinity', salinity.append, 10)
    node.create_subscription(Odometry, 'auv/navigation/odom', nav.append, 10)
    ref = node.create_publisher(SpeedHeadingReference, 'auv/reference', 10)
    try:
        assert spin_until(executor, lambda: nav and salinity, 30.0), \
            (tmp_path / 'world.log').read_text()
        start = nav[-1].pose.pose.position.x
        command = SpeedHeadingReference(speed=0.5, heading=0.0, depth=0.5)
        ref.publish(command)

        def moved():
            ref.publish(command)
            return nav[-1].pose.pose.position.x > start + 1.0 and salinity[-1].depth > 0.05
        assert spin_until(executor, moved, 30.0)
        reading = salinity[-1]
        # 40 m downstream of the hose, on the plume axis: fresher than the 35 ppt sea
        assert 0.0 < reading.salinity < 35.0
        assert reading.robot_id == 'auv' and reading.temperature == pytest.approx(24.0)
    finally:
        executor.shutdown()
        node.destroy_node()
        stop_process(proc)


def test_commands_are_the_only_witnesses_and_applied_first(rclpy_context):
    """Each robot's command topics (by its vehicle's capabilities) are its lockstep witnesses;
    a command is applied before its stamp is witnessed, and a rejected one still witnesses."""
    import math as _math

    import rclpy
    from geometry_msgs.msg import TwistStamped
    from plume_bringup.testing import spin_until
    from plume_msgs.msg import SpeedHeadingReference
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from plume_sim.world_node import WorldNode
    world = WorldNode(context=rclpy_context, parameter_overrides=[
        Parameter('scenario', value='webots'),
        Parameter('robots', value=['k1 khepera3 5 2 0 0', 'u1 unicycle 4 1 0 0']),
        Parameter('real_time_factor', value=0.0),
        Parameter('control_periods', value=['k1:0.1', 'u1:0.1']),
        Parameter('sync_timeout', value=30.0)])
    probe = rclpy.create_node('commander', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(world)
    executor.add_node(probe)
    try:
        assert world._witness_topics == {'k1': ['k1/cmd_vel'],
                                         'u1': ['u1/cmd_vel', 'u1/reference']}
        topics = {name for name, _ in world.get_topic_names_and_types()
                  if world.count_subscribers(name) and 'status' in name}
        assert not topics                            # no status topic is a witness any more
        seen_at_apply = []
        command_twist = world.world.command_twist

        def recording(name, *args):
            seen_at_apply.append((name, world.lockstep.stamps.get(name), args))
            command_twist(name, *args)
        world.world.command_twist = recording
        cmd = probe.create_publisher(TwistStamped, 'k1/cmd_vel', 10)
        ref = probe.create_publisher(SpeedHeadingReference, 'u1/reference', 10)
        assert spin_until(executor, lambda: world.count_subscribers('k1/cmd_vel') and
                          world.count_subscribers('u1/reference'), 10.0)
        # the gate holds the world at the first tick of both controllers (0.1 s)
        assert spin_until(executor, lambda: world.world.t >= 0.1, 10.0)
        assert sorted(world.lockstep.blocking(world.world.t)) == ['k1', 'u1']
        assert world.world.t < 0.1 + 0.032 + 1e-9
        command = TwistStamped()
        command.header.stamp.nanosec = 100_000_000
        command.twist.linear.x = 0.05
        cmd.publish(command)
        assert spin_until(executor, lambda: world.lockstep.stamps['k1'] == pytest.approx(0.1),
                          10.0)
        assert seen_at_apply == [('k1', None, (0.05, 0.0, 0.0))]   # applied, then witnessed
        bad = SpeedHeadingReference(speed=_math.nan)             # rejected, still a witness
        bad.header.stamp.nanosec = 100_000_000
        ref.publish(bad)
        assert spin_until(executor, lambda: world.lockstep.stamps['u1'] == pytest.approx(0.1),
                          10.0)
        assert world.lockstep.blocking(world.world.t) == []
    finally:
        executor.shutdown()
        probe.destroy_node()
        world.destroy_node()


def test_world_silence_topic_mutes_a_lost_robot_and_rejects_unknown_names(rclpy_context):
    """/world/silence (the launcher's monitor, for a robot whose host died) silences that
    robot in the world once; an unknown name is rejected and counted, not raised."""
    import rclpy
    from plume_bringup.testing import spin_until
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from plume_sim.world_node import WorldNode
    world = WorldNode(context=rclpy_context, parameter_overrides=[
        Parameter('scenario', value='webots'),
        Parameter('robots', value=['k1 khepera3 5 2 0 0', 'k2 khepera3 5 1 0 0']),
        Parameter('real_time_factor', value=0.0)])
    probe = rclpy.create_node('monitor_probe', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(world)
    executor.add_node(probe)
    try:
        calls = []
        silence = world.world.silence

        def counting(name):
            calls.append(name)
            silence(name)
        world.world.silence = counting
        pub = probe.create_publisher(String, '/world/silence', 10)
        assert spin_until(executor, lambda: pub.get_subscription_count() > 0, 10.0)
        assert not world.world.silenced
        pub.publish(String(data='k9'))
        assert spin_until(executor,
                          lambda: world.rejects.rejected['silence_unknown_robot'] == 1, 10.0)
        assert not world.world.silenced and calls == []
        pub.publish(String(data='k2'))
        pub.publish(String(data='k2'))                      # a repeat changes nothing
        pub.publish(String(data='k9'))                      # sent after both: all arrived
        assert spin_until(executor,
                          lambda: world.rejects.rejected['silence_unknown_robot'] == 2, 10.0)
        assert world.world.silenced == {'k2'} and calls == ['k2']
        assert not world.world.line_of_sight('k1', 'k2')   # its IR board is off
    finally:
        executor.shutdown()
