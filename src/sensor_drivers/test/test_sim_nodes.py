"""Simulated driver nodes in sim time: rates, noise, odour response, occlusion, modem ranges."""

import math

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from nav_msgs.msg import Odometry  # noqa: E402
from plume_msgs.msg import (AcousticFrame, AcousticRange, LineOfSight,  # noqa: E402
                            OdourConcentration, OdourReading, RangeBearingArray, WindReading,
                            WorldInfo)
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from sensor_drivers.nodes.common import (ACOUSTIC_QOS, LATCHED_QOS, RELIABLE_QOS,  # noqa: E402
                                         SENSOR_QOS, sec_to_stamp, stamp_to_sec)

pytestmark = pytest.mark.ros


class _SimWorld:
    """A minimal stand-in for the world node: /clock, /world/info, ground truth."""

    def __init__(self, context, robots, driver):
        self.executor = SingleThreadedExecutor(context=context)
        self.node = rclpy.create_node('fake_world', context=context)
        self.driver = driver
        self.executor.add_node(self.node)
        self.executor.add_node(driver)
        self.clock = self.node.create_publisher(Clock, '/clock', 10)
        self.info = self.node.create_publisher(WorldInfo, '/world/info', LATCHED_QOS)
        self.odom = {name: self.node.create_publisher(Odometry, f'/{name}/ground_truth/odom',
                                                      RELIABLE_QOS) for name in robots}
        self.poses = dict(robots)
        msg = WorldInfo(scenario='test', seed=7, robot_ids=list(robots), time_step=0.01)
        msg.mean_flow.x = -1.0
        self.info.publish(msg)
        self.t = 0.0

    def publish_poses(self):
        for name, (x, y, yaw) in self.poses.items():
            odom = Odometry()
            odom.header.stamp = sec_to_stamp(self.t)
            odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
            odom.pose.pose.orientation.z = math.sin(yaw / 2)
            odom.pose.pose.orientation.w = math.cos(yaw / 2)
            self.odom[name].publish(odom)

    def run(self, until, dt, on_step=None, spins=3):
        while self.t < until - 1e-9:
            self.t = round(self.t + dt, 9)
            self.clock.publish(Clock(clock=sec_to_stamp(self.t)))
            if on_step is not None:
                on_step(self.t)
            self.publish_poses()
            for _ in range(spins):
                self.executor.spin_once(timeout_sec=0.002)

    def run_until(self, predicate, dt, wall_timeout=20.0, on_step=None):
        """Advance sim time until ``predicate()`` (discovery done), with a wall deadline."""
        import time
        deadline = time.monotonic() + wall_timeout
        while not predicate():
            assert time.monotonic() < deadline, 'driver never produced output'
            self.run(self.t + dt, dt, on_step)

    def close(self):
        self.executor.remove_node(self.driver)
        self.driver.destroy_node()
        self.node.destroy_node()
        self.executor.shutdown()


def _sim_params(**values):
    return [Parameter('use_sim_time', value=True)] + [Parameter(k, value=v)
                                                      for k, v in values.items()]


def test_sim_wind_rate_and_noise_in_sim_time(rclpy_context):
    from sensor_drivers.nodes.sim_wind_node import SimWindNode
    driver = SimWindNode(context=rclpy_context, namespace='k1',
                         parameter_overrides=_sim_params(rate=10.0, seed=42))
    world = _SimWorld(rclpy_context, {'k1': (0.0, 0.0, 0.0)}, driver)
    readings = []
    world.node.create_subscription(WindReading, '/k1/wind', readings.append, SENSOR_QOS)
    try:
        world.run_until(lambda: len(readings) >= 2, 0.02)  # discovery and first samples
        start = len(readings)
        t0 = world.t
        world.run(t0 + 30.0, 0.02)
        stamps = [stamp_to_sec(m.header.stamp) for m in readings[start:]]
        in_window = [s for s in stamps if t0 < s <= t0 + 30.0]
        # 10 Hz in sim time: 300 readings in 30 s (one timer phase either way)
        assert abs(len(in_window) - 300) <= 3
        directions = np.array([m.direction for m in readings[start:]])
        # (7.14) sigma_a = 0.1 m/s on 1 m/s from the front (wind blows to -x, robot faces +x)
        assert np.mean(directions) == pytest.approx(0.0, abs=0.02)
        assert np.std(directions) == pytest.approx(0.1, rel=0.15)
        assert readings[-1].robot_id == 'k1'
        # graph and headless agree: the node's readings are exactly the rig's samples from
        # the generator a headless runner gets from driver_generator(42, 'k1', 'wind_driver')
        from sensor_drivers.core import driver_generator
        from sensor_drivers.core.rigs import make_rig
        rig = make_rig('wind', {'rate': 10.0}, driver_generator(42, 'k1', 'wind_driver'))
        expected = [rig.sample((-1.0, 0.0, 0.0), 0.0, 0.0) for _ in range(len(readings) + 50)]
        directions = [e.direction for e in expected]
        first = directions.index(readings[0].direction)   # readings before discovery are lost
        assert [m.direction for m in readings] == directions[first:first + len(readings)]
        assert [m.speed for m in readings] == [e.speed for e in
                                               expected[first:first + len(readings)]]
    finally:
        world.close()


def test_sim_odour_response_and_recovery_in_sim_time(rclpy_context):
    from sensor_drivers.nodes.sim_odour_node import SimOdourNode
    driver = SimOdourNode(context=rclpy_context, namespace='k1',
                          parameter_overrides=_sim_params(rate=200.0))
    world = _SimWorld(rclpy_context, {'k1': (0.0, 0.0, 0.0)}, driver)
    truth = world.node.create_publisher(OdourConcentration, '/k1/ground_truth/odour',
                                        RELIABLE_QOS)
    readings = []
    world.node.create_subscription(OdourReading, '/k1/odour', readings.append, SENSOR_QOS)
    on, off = math.inf, math.inf

    def plume(t):
        # the world's truth at the sensor: a unit step on [on, off)
        truth.publish(OdourConcentration(robot_id='k1', concentration=float(on <= t < off)))
    try:
        world.run_until(lambda: len(readings) >= 2, 0.005, on_step=plume)
        on, off = world.t + 1.0, world.t + 3.0
        world.run(world.t + 5.0, 0.005, plume)
        series = [(stamp_to_sec(m.header.stamp), m.raw) for m in readings]
        rise = next(t for t, v in series if t > on and v >= 0.9) - on
        decay = next(t for t, v in series if t > off and v <= 0.1) - off
        # 0.13 s to 90 % and 0.41 s to 10 % (5.3.2), to within the 5 ms sample period plus
        # one step of truth latency
        assert rise == pytest.approx(0.13, abs=0.02)
        assert decay == pytest.approx(0.41, abs=0.02)
        assert max(v for _, v in series) == pytest.approx(1.0, abs=0.01)
    finally:
        world.close()


def _range_bearing_world(rclpy_context, robots, **params):
    """k1's simulated IR board in a stand-in world: (world, line-of-sight publisher, arrays)."""
    from sensor_drivers.nodes.sim_range_bearing_node import SimRangeBearingNode
    driver = SimRangeBearingNode(context=rclpy_context, namespace='k1',
                                 parameter_overrides=_sim_params(rate=10.0, **params))
    world = _SimWorld(rclpy_context, robots, driver)
    sight = world.node.create_publisher(LineOfSight, '/k1/ground_truth/line_of_sight',
                                        RELIABLE_QOS)
    arrays = []
    world.node.create_subscription(RangeBearingArray, '/k1/range_bearing', arrays.append,
                                   SENSOR_QOS)
    return world, sight, arrays


def test_sim_range_bearing_occlusion_and_noise(rclpy_context):
    robots = {'k1': (0.0, 0.0, 0.0), 'k2': (1.0, 0.0, 0.0), 'k3': (0.0, 2.0, 0.0),
              'k4': (3.0, 0.0, 0.0)}  # k4 hides behind k2
    world, sight, arrays = _range_bearing_world(rclpy_context, robots)

    def line_of_sight(t):
        # the world's occlusion (its vehicle cylinders): k4 hides behind k2
        sight.publish(LineOfSight(observer_id='k1', robot_ids=['k2', 'k3', 'k4'],
                                  visible=[True, True, False]))
    try:
        world.run_until(lambda: any(len(a.measurements) == 2 for a in arrays), 0.02,
                        on_step=line_of_sight)
        world.run(world.t + 40.0, 0.02, line_of_sight)
        seen = [a for a in arrays if len(a.measurements) == 2]
        assert len(seen) > 300
        names = {m.neighbour_id for a in seen for m in a.measurements}
        assert names == {'k2', 'k3'}
        k2 = np.array([m.range for a in seen for m in a.measurements if m.neighbour_id == 'k2'])
        k3b = np.array([m.bearing for a in seen for m in a.measurements
                        if m.neighbour_id == 'k3'])
        assert np.mean(k2) == pytest.approx(1.0, abs=0.02)
        assert np.std(k2) == pytest.approx(0.1, rel=0.2)
        assert np.mean(k3b) == pytest.approx(math.pi / 2, abs=0.03)
        assert np.std(k3b) == pytest.approx(0.15, rel=0.2)
    finally:
        world.close()


def test_sim_range_bearing_takes_every_pose_from_the_same_tick(rclpy_context):
    """Two robots 1 m apart driving +x at 2 m/s: each reading measures 1 m, not the
    neighbour's pose of a later tick (0.04 m further per 0.02 s step)."""
    world, sight, arrays = _range_bearing_world(
        rclpy_context, {'k1': (0.0, 0.0, 0.0), 'k2': (1.0, 0.0, 0.0)},
        range_rel_sigma=0.0, bearing_sigma=0.0)

    def move(t):
        # the world's step: k1 and k2 at x = 2 t and 1 + 2 t, their truths stamped t
        world.poses = {'k1': (2.0 * t, 0.0, 0.0), 'k2': (1.0 + 2.0 * t, 0.0, 0.0)}
        msg = LineOfSight(observer_id='k1', robot_ids=['k2'], visible=[True])
        msg.header.stamp = sec_to_stamp(t)
        sight.publish(msg)
    try:
        world.run_until(lambda: len(arrays) >= 2, 0.02, on_step=move)
        world.run(world.t + 10.0, 0.02, move, spins=10)   # every truth delivered
        ranges = [m.range for a in arrays[1:] for m in a.measurements]
        assert len(ranges) > 80
        assert max(abs(r - 1.0) for r in ranges) < 1e-6, sorted(ranges)[-3:]
    finally:
        world.close()


def test_sim_modem_range_from_world_timestamps(rclpy_context):
    from sensor_drivers.nodes.sim_modem_node import SimModemNode
    driver = SimModemNode(context=rclpy_context, namespace='auv',
                          parameter_overrides=_sim_params())
    world = _SimWorld(rclpy_context, {'auv': (0.0, 0.0, 0.0)}, driver)
    tx = world.node.create_publisher(AcousticFrame, '/auv/modem/tx', RELIABLE_QOS)
    world_rx = world.node.create_publisher(AcousticFrame, '/world/acoustic_rx', ACOUSTIC_QOS)
    ranges, heard = [], []
    world.node.create_subscription(AcousticRange, '/auv/modem/range', ranges.append,
                                   RELIABLE_QOS)
    world.node.create_subscription(AcousticFrame, '/world/acoustic_tx', heard.append,
                                   ACOUSTIC_QOS)
    r, c = 30.0, 1500.0
    replied = []

    def step(t):
        if not heard and 1.0 < t and int(t * 100) % 10 == 0:
            tx.publish(AcousticFrame(destination_id='leader_a', kind=0, payload=[1, 2, 3, 4]))
        if heard and not replied:
            t_tx = stamp_to_sec(heard[0].send_stamp)
            t_rx = t_tx + 2 * r / c + 2 * 0.05 + 0.5
            if t >= t_rx:
                reply = AcousticFrame(source_id='leader_a', destination_id='auv', kind=1,
                                      payload=[9, 9, 9, 9])
                reply.header.frame_id = 'auv'
                reply.send_stamp = sec_to_stamp(t_rx - r / c - 0.05)
                reply.receive_stamp = sec_to_stamp(t_rx)
                world_rx.publish(reply)
                replied.append(t)
    try:
        world.run(6.0, 0.01, step)
        assert heard and heard[0].source_id == 'auv' and list(heard[0].payload) == [1, 2, 3, 4]
        assert len(ranges) == 1
        assert ranges[0].range == pytest.approx(r, abs=1e-6)
        assert ranges[0].responder_id == 'leader_a' and ranges[0].requester_id == 'auv'
    finally:
        world.close()


def test_wind_calibration_node_on_a_simulated_turntable(rclpy_context, tmp_path, rng):
    """The calibration command turns the robot (cmd_vel -> encoders), records, writes a file
    with which the estimator recovers the direction."""
    from geometry_msgs.msg import TwistStamped
    from plume_msgs.msg import WheelEncoders

    from sensor_drivers.core.sim_models import wrap_angle
    from sensor_drivers.core.wind_estimator import (ThermistorRingModel, WindCalibration,
                                                    WindDirectionEstimator)
    from sensor_drivers.nodes.wind_calibration_node import WindCalibrationNode
    output = tmp_path / 'board.cal'
    node = WindCalibrationNode(context=rclpy_context, namespace='k1', parameter_overrides=[
        *_sim_params(output_file=str(output), directions=16, samples_per_direction=4,
                     settle_s=0.1, turn_rate=2.0, control_period=0.05)])
    world = _SimWorld(rclpy_context, {'k1': (0.0, 0.0, 0.0)}, node)
    ring = ThermistorRingModel(rng, noise=5.0)
    wind_pub = world.node.create_publisher(WindReading, '/k1/wind', SENSOR_QOS)
    enc_pub = world.node.create_publisher(WheelEncoders, '/k1/wheel_encoders', SENSOR_QOS)
    state = {'omega': 0.0, 'heading': 0.0}
    world.node.create_subscription(TwistStamped, '/k1/cmd_vel',
                                   lambda m: state.update(omega=m.twist.angular.z),
                                   RELIABLE_QOS)
    axle, dt = 0.0841, 0.05

    def turntable(t):
        turn = state['omega'] * dt
        state['heading'] += turn
        enc_pub.publish(WheelEncoders(left_increment=-turn * axle / 2,
                                      right_increment=turn * axle / 2, interval=dt))
        raw = ring.raw(wrap_angle(math.pi - state['heading']), 1.0)
        wind_pub.publish(WindReading(thermistor_raw=[int(v) for v in raw]))
    try:
        import time
        deadline = time.monotonic() + 60.0
        while not node.finished and time.monotonic() < deadline:
            # enough spins per step that no best-effort encoder increment is dropped
            world.run(world.t + 1.0, dt, turntable, spins=8)
        assert node.finished and output.exists()
        assert state['heading'] == pytest.approx(15 * 2 * math.pi / 16, abs=0.02)
        estimator = WindDirectionEstimator(WindCalibration.load(output))
        errors = [wrap_angle(estimator.estimate(ring.raw(a, 1.0))[0] - a)
                  for a in np.linspace(-3.0, 3.0, 25)]
        # 16 directions, 22.5 deg apart: the refinement beats nearest-direction rounding
        # (at most 11.25 deg) everywhere, and is a few degrees on average
        assert np.max(np.abs(errors)) < math.radians(11.25)
        assert np.sqrt(np.mean(np.square(errors))) < math.radians(5.0)
    finally:
        world.close()


@pytest.mark.parametrize('module, cls, name, value, match', [
    ('sim_wind_node', 'SimWindNode', 'sigma_axis', -0.1, 'sigma_axis'),
    ('sim_odour_node', 'SimOdourNode', 'baseline_window', -1.0, 'baseline_window'),
    ('sim_odour_node', 'SimOdourNode', 'rate', 0.0, 'rate'),
    ('sim_modem_node', 'SimModemNode', 'role', 'boss', 'role'),
    ('sim_range_bearing_node', 'SimRangeBearingNode', 'emitter_bias_ids', ['k2', 'k3'],
     'emitter_bias'),
])
def test_sim_driver_rejects_bad_parameters_naming_them(rclpy_context, module, cls, name, value,
                                                       match):
    import importlib
    node_class = getattr(importlib.import_module(f'sensor_drivers.nodes.{module}'), cls)
    with pytest.raises(ValueError, match=match):
        node_class(context=rclpy_context, parameter_overrides=[Parameter(name, value=value)])


@pytest.mark.parametrize('module, cls, name, value', [
    ('sim_odour_node', 'SimOdourNode', 'rise_90', -0.1),
    ('sim_salinity_node', 'SimSalinityNode', 'noise', 'uniform'),
    ('sim_gps_compass_node', 'SimGpsCompassNode', 'origin_lat_deg', 120.0),
    ('sim_range_bearing_node', 'SimRangeBearingNode', 'bearing_sigma', -1.0),
])
def test_sim_model_parameters_checked_at_start_up(rclpy_context, module, cls, name, value):
    import importlib
    node_class = getattr(importlib.import_module(f'sensor_drivers.nodes.{module}'), cls)
    with pytest.raises(ValueError, match=name):
        node_class(context=rclpy_context, parameter_overrides=[Parameter(name, value=value)])


def test_serial_wind_driver_on_an_emulated_board_in_sim_time(rclpy_context, tmp_path):
    """Hardware wind driver in the simulated graph: the emulated board turns the world's flow
    into raw NTCs (and writes its calibration); the serial driver's direction follows."""
    from sensor_drivers.nodes.emulated_board_node import EmulatedBoardNode
    from sensor_drivers.nodes.serial_wind_node import SerialWindNode
    link, cal = str(tmp_path / 'ttyWIND'), str(tmp_path / 'ring.cal')
    emulator = EmulatedBoardNode(context=rclpy_context, namespace='k1', parameter_overrides=[
        *_sim_params(device='wind', link_path=link, calibration_output=cal, rate=10.0)])
    world = _SimWorld(rclpy_context, {'k1': (0.0, 0.0, math.pi / 2)}, emulator)
    readings = []
    world.node.create_subscription(WindReading, '/k1/wind', readings.append, SENSOR_QOS)
    driver = None
    try:
        import pathlib
        world.run_until(lambda: pathlib.Path(cal).exists(), 0.02)
        driver = SerialWindNode(context=rclpy_context, namespace='k1', parameter_overrides=[
            *_sim_params(port=link, calibration_file=cal)])
        world.executor.add_node(driver)
        world.run_until(lambda: len(readings) >= 200, 0.02, wall_timeout=60.0)
        directions = np.array([m.direction for m in readings])
        # wind blows to -x, the robot faces +y: the wind comes from its right, -pi/2;
        # (7.14) 0.1 m/s on 1 m/s gives 0.1 rad; the ring estimate adds a small bias (measured
        # 0.013-0.032 rad over four runs) and the mean of 200 readings a standard error of
        # ~0.007 rad: 0.05 rad (3 deg) still tells a working driver from a wrong direction
        assert np.mean(directions) == pytest.approx(-math.pi / 2, abs=0.05)
        assert 0.08 < np.std(directions) < 0.14
    finally:
        if driver is not None:
            world.executor.remove_node(driver)
            driver.destroy_node()
        world.close()
