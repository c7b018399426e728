"""Sensor rigs: the sim nodes' parameters, today's noise streams, named errors, one odour path."""

import dataclasses
import importlib
import math
import pathlib
import zlib

import numpy as np
import pytest
import yaml

from sensor_drivers.core.rigs import (DRIVER_NODE_NAMES, GpsCompassRigParams, make_modem,
                                      make_rig, NODE_ONLY_PARAMETERS, OdourRigParams,
                                      PARAMS_TYPES, params_from_values, RangeBearingRigParams,
                                      RIG_TYPES, SalinityRigParams, WindRigParams)
from sensor_drivers.core.sim_models import (BaselineSubtractor, driver_generator,
                                            GpsCompassModel, OdourSensorModel, RangeBearingModel,
                                            SalinityProbeModel, WindSensorModel)

ROOT = pathlib.Path(__file__).resolve().parents[3]

NODES = {
    'wind': ('sim_wind_node', 'SimWindNode'),
    'odour': ('sim_odour_node', 'SimOdourNode'),
    'range_bearing': ('sim_range_bearing_node', 'SimRangeBearingNode'),
    'salinity': ('sim_salinity_node', 'SimSalinityNode'),
    'gps_compass': ('sim_gps_compass_node', 'SimGpsCompassNode'),
    'modem': ('sim_modem_node', 'SimModemNode'),
}


def _node_class(sensor):
    module, cls = NODES[sensor]
    return getattr(importlib.import_module(f'sensor_drivers.nodes.{module}'), cls)


def _plain(value):
    """A parameter value for comparison: sequences as lists."""
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') else value


# ----------------------------------------------------------------------------- parameters
@pytest.mark.ros
@pytest.mark.parametrize('sensor', sorted(NODES))
def test_rig_params_are_the_sim_nodes_declared_parameters(rclpy_context, sensor):
    """Field names, defaults and types equal what the sim driver node declares."""
    pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
    from rclpy.parameter import Parameter
    node = _node_class(sensor)(context=rclpy_context)
    try:
        assert node.get_name() == DRIVER_NODE_NAMES[sensor]
        declared = set(node.list_parameters([], 0).names) - NODE_ONLY_PARAMETERS
        fields = dataclasses.fields(PARAMS_TYPES[sensor])
        assert declared == {f.name for f in fields}
        for field in fields:
            value = node.get_parameter(field.name)
            assert _plain(value.value) == _plain(field.default), field.name
            assert value.type_ == Parameter.Type.from_parameter_value(_plain(field.default))
    finally:
        node.destroy_node()


def test_node_only_parameters_are_not_rig_fields():
    for params_type in PARAMS_TYPES.values():
        assert not {f.name for f in dataclasses.fields(params_type)} & NODE_ONLY_PARAMETERS
    assert set(RIG_TYPES) | {'modem'} == set(DRIVER_NODE_NAMES) == set(PARAMS_TYPES)


@pytest.mark.parametrize('path', sorted((ROOT / 'config' / 'params').glob('drivers_*.yaml')),
                         ids=lambda p: p.name)
def test_driver_parameter_files_build_rigs(path):
    """Every sim-driver block of the parameter files is valid rig input."""
    by_node = {node: sensor for sensor, node in DRIVER_NODE_NAMES.items()}
    blocks = 0
    for key, block in yaml.safe_load(path.read_text()).items():
        sensor = by_node.get(key.split('/')[-1])
        values = block['ros__parameters']
        if sensor is None or not set(values) <= {f.name for f in dataclasses.fields(
                PARAMS_TYPES[sensor])} | NODE_ONLY_PARAMETERS:
            continue                      # serial-driver settings
        blocks += 1
        if sensor == 'modem':
            make_modem('auv', values)
        else:
            rig = make_rig(sensor, values, np.random.default_rng(0))
            assert rig.period == pytest.approx(1.0 / values.get('rate', rig.params.rate))
    if path.name == 'drivers_sim.yaml':
        assert blocks == 6


# ----------------------------------------------------------------------------- streams
def test_driver_generator_is_the_crc_mixed_stream():
    """The sim drivers' stream (seed, crc32('<robot>/<node>')) is unchanged."""
    expected = np.random.default_rng([42, zlib.crc32(b'k1/odour_driver')]).random(5)
    np.testing.assert_array_equal(driver_generator(42, 'k1', 'odour_driver').random(5),
                                  expected)


def test_wind_rig_reproduces_the_model_samples():
    params = WindRigParams(sigma_axis=0.1, sigma_direction=0.05)
    rig = make_rig('wind', dataclasses.asdict(params), driver_generator(7, 'k1', 'wind_driver'))
    model = WindSensorModel(driver_generator(7, 'k1', 'wind_driver'), 0.1, 0.05)
    flows = np.random.default_rng(1).normal(0.0, 1.0, (200, 3))
    for k, flow in enumerate(flows):
        sample = rig.sample(flow, 0.01 * k, 0.1 * k)
        direction, speed = model.sample(flow, 0.01 * k)
        assert (sample.direction, sample.speed) == (direction, speed)
        assert sample.direction_variance == model.direction_variance(speed)
        assert sample.speed_variance == 0.1 ** 2


def test_odour_rig_reproduces_the_model_and_baseline():
    values = {'rate': 20.0, 'rise_90': 0.2, 'decay_10': 0.5, 'baseline': 3.0, 'noise': 0.4,
              'gain': 2.0, 'baseline_window': 1.0}
    rig = make_rig('odour', values, driver_generator(7, 'k1', 'odour_driver'))
    model = OdourSensorModel(driver_generator(7, 'k1', 'odour_driver'), 0.05, 0.2, 0.5, 3.0,
                             0.4, 2.0)
    baseline = BaselineSubtractor(1.0)
    concentration = np.abs(np.random.default_rng(2).normal(0.0, 5.0, 100))
    for k, c in enumerate(concentration):
        t = 0.05 * k
        sample = rig.sample(c, t)
        raw = model.update(c, t)
        value, raw_air, ready = baseline.update(raw, t)
        assert (sample.raw, sample.raw_air, sample.value, sample.ready) == (raw, raw_air, value,
                                                                            ready)
    assert sample.ready


def test_range_bearing_rig_reproduces_the_model_in_sorted_order():
    values = {'emitter_bias_ids': ['k3', ''], 'emitter_bias_factors': [0.8, 1.0],
              'elevation_sigma': 0.02, 'max_range': 3.0}
    rig = make_rig('range_bearing', values, driver_generator(7, 'k1', 'range_bearing_driver'))
    model = RangeBearingModel(driver_generator(7, 'k1', 'range_bearing_driver'), 0.1, 0.15,
                              {'k3': 0.8}, 0.02, 3.0)
    own = np.array([0.0, 0.0, 0.0, 0.3])
    neighbours = {'k4': (3, np.array([5.0, 0.0, 0.0, 0.0])),      # out of range
                  'k3': (2, np.array([0.0, 1.0, 0.2, 0.0])),
                  'k2': (1, np.array([1.0, 0.5, 0.0, 1.0])),
                  'k5': (4, np.array([-1.0, 0.0, 0.0, 0.0]))}     # occluded
    visible = {'k5': False}
    for k in range(50):
        samples = rig.sample(own, neighbours, visible, 0.1 * k)
        expected = []
        for name in sorted(neighbours):
            number, pose = neighbours[name]
            m = model.measure(own, pose, visible.get(name, True), emitter_id=name)
            if m is not None:
                expected.append((name, number, *m, *model.variances(m[0])))
        assert [dataclasses.astuple(s) for s in samples] == expected
    assert [s.neighbour_id for s in samples] == ['k2', 'k3']


def test_salinity_and_gps_rigs_reproduce_the_models():
    salinity = make_rig('salinity', {'sigma': 0.2, 'tau': 0.5},
                        driver_generator(7, 'auv', 'salinity_driver'))
    probe = SalinityProbeModel(driver_generator(7, 'auv', 'salinity_driver'), 0.2, 0.5)
    gps = make_rig('gps_compass', {'position_sigma': 0.5},
                   driver_generator(7, 'asv', 'gps_compass_driver'))
    receiver = GpsCompassModel(driver_generator(7, 'asv', 'gps_compass_driver'), 0.5)
    for k in range(50):
        truth = 34.0 + math.sin(0.1 * k)
        sample = salinity.sample(truth, 0.1 * k)
        assert (sample.salinity, sample.salinity_variance) == probe.sample(truth, 0.1 * k)
        pose = (float(k), 2.0 * k, -0.5, 0.1 * k)
        fix = gps.sample(pose, 0.2 * k)
        assert (fix.x, fix.y, fix.heading, fix.latitude, fix.longitude) == \
            receiver.sample(pose)
        assert (fix.altitude, fix.position_variance, fix.heading_variance) == \
            (-0.5, 0.25, 0.01 ** 2)


def test_rig_period_is_one_over_rate():
    assert make_rig('gps_compass', {}, np.random.default_rng(0)).period == 0.2
    assert make_rig('odour', {'rate': 50}, np.random.default_rng(0)).period == 0.02


def test_params_from_values_takes_node_blocks_and_arrays():
    import array
    params = params_from_values('range_bearing', {
        'seed': 3, 'robot_id': 'k1', 'use_sim_time': True, 'diagnostic_period': 2.0,
        'max_range': 2, 'emitter_bias_factors': array.array('d', [0.9])})
    assert params == RangeBearingRigParams(max_range=2.0, emitter_bias_factors=(0.9,))
    assert params_from_values('salinity', SalinityRigParams()) == SalinityRigParams()
    assert dataclasses.replace(OdourRigParams(), rate=5.0).rate == 5.0
    assert make_modem('auv', {'sound_speed': 1480}).sound_speed == 1480.0


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize('sensor, values, match', [
    ('wind', {'sigma_axes': 0.1}, r"wind_driver\.sigma_axes: unknown parameter \(did you mean "
                                  r"'sigma_axis'\?\)"),
    ('wind', {'rate': 'fast'}, r'wind_driver\.rate: expected a number'),
    ('wind', {'rate': True}, r'wind_driver\.rate: expected a number'),
    ('wind', {'sigma_axis': -0.1}, r'wind_driver\.sigma_axis: must be >= 0'),
    ('odour', {'rate': 0.0}, r'odour_driver\.rate: must be > 0'),
    ('odour', {'baseline_window': -1.0}, r'odour_driver\.baseline_window: must be >= 0'),
    ('odour', {'rise_90': -0.1}, r'odour_driver\.rise_90'),
    ('odour', {'sensor_height': 0.1}, r'odour_driver\.sensor_height: unknown parameter'),
    ('range_bearing', {'emitter_bias_ids': ['k2', 'k3']},
     r'range_bearing_driver\.emitter_bias_ids: .*same length'),
    ('range_bearing', {'emitter_bias_ids': ['k2'], 'emitter_bias_factors': [0.0]},
     r'range_bearing_driver\.emitter_bias_factors: factor of k2'),
    ('range_bearing', {'emitter_bias_ids': 'k2'},
     r'range_bearing_driver\.emitter_bias_ids: expected a list'),
    ('range_bearing', {'emitter_bias_factors': [1.0, 'x']},
     r'range_bearing_driver\.emitter_bias_factors\[1\]: expected a number'),
    ('range_bearing', {'max_range': -1.0}, r'range_bearing_driver\.max_range: must be >= 0'),
    ('range_bearing', {'robot_radius': 0.065}, r'range_bearing_driver\.robot_radius: unknown'),
    ('salinity', {'noise': 'uniform'}, r'salinity_driver\.noise'),
    ('salinity', {'noise': 1.0}, r'salinity_driver\.noise: expected a string'),
    ('gps_compass', {'origin_lat_deg': 120.0}, r'gps_compass_driver\.origin_lat_deg'),
    ('wnd', {}, r"unknown sensor rig 'wnd' \(did you mean 'wind'\?\)"),
    ('modem', {}, r'make_modem'),
])
def test_make_rig_errors_name_the_field(sensor, values, match):
    with pytest.raises(ValueError, match=match):
        make_rig(sensor, values, np.random.default_rng(0))


def test_make_modem_errors_name_the_field():
    with pytest.raises(ValueError, match=r'modem_driver\.role'):
        make_modem('auv', {'role': 'boss'})
    with pytest.raises(ValueError, match=r'modem_driver\.sound_speed'):
        make_modem('auv', {'sound_speed': 0.0})
    with pytest.raises(ValueError, match=r"modem_driver\.bitrate: unknown parameter \(did you "
                                         r"mean 'bit_rate'\?\)"):
        make_modem('auv', {'bitrate': 40.0})


def test_rig_rejects_the_wrong_parameters_type():
    from sensor_drivers.core.rigs import WindRig
    with pytest.raises(TypeError, match='WindRigParams'):
        WindRig(GpsCompassRigParams(), np.random.default_rng(0))


# ----------------------------------------------------------------------------- one odour path
def _odom(world, name, stamp):
    from plume_sim.conversions import odometry_msg
    return odometry_msg(world, name, stamp)


@pytest.mark.ros
def test_sim_odour_node_publishes_the_odour_rig_of_the_worlds_truth(rclpy_context):
    """Through the graph: world truth (OdourConcentration of a real World, published before
    each /clock as the world node does) -> sim odour node -> OdourReading equals OdourRig fed
    with World.odour_concentration at the sample times, seeded with the driver's stream."""
    pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
    import rclpy
    from nav_msgs.msg import Odometry
    from plume_msgs.msg import OdourConcentration, OdourReading, WorldInfo
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    from plume_sim.core.world import World
    from plume_sim.conversions import odour_truth_msgs, to_time_msg
    from sensor_drivers.nodes.common import LATCHED_QOS, RELIABLE_QOS, SENSOR_QOS, stamp_to_sec
    from sensor_drivers.nodes.sim_odour_node import SimOdourNode

    world = World.from_config({'scenario': 'wind_tunnel', 'time_step': 0.01}, [
        {'name': 'k1', 'platform': 'khepera3', 'start': {'x': 13.2, 'y': 1.9},
         'options': {'odour_sensor_height': 0.05}}], seed=3)
    values = {'rate': 20.0, 'noise': 50.0, 'baseline': 100.0, 'baseline_window': 0.3}
    driver = SimOdourNode(context=rclpy_context, namespace='k1', parameter_overrides=[
        Parameter('use_sim_time', value=True), Parameter('seed', value=42),
        *(Parameter(k, value=v) for k, v in values.items())])
    fake = rclpy.create_node('fake_world', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(driver)
    executor.add_node(fake)
    clock = fake.create_publisher(Clock, '/clock', 10)
    info = fake.create_publisher(WorldInfo, '/world/info', LATCHED_QOS)
    odom = fake.create_publisher(Odometry, '/k1/ground_truth/odom', RELIABLE_QOS)
    truth_pub = fake.create_publisher(OdourConcentration, '/k1/ground_truth/odour', RELIABLE_QOS)
    readings, inputs, truths = [], [], {}
    fake.create_subscription(OdourReading, '/k1/odour', readings.append, SENSOR_QOS)
    info.publish(WorldInfo(scenario='test', seed=7, robot_ids=['k1'], time_step=world.dt))
    import time

    def spin_until(predicate, timeout=10.0):
        deadline = time.monotonic() + timeout
        while not predicate():
            assert time.monotonic() < deadline, 'timed out'
            executor.spin_once(timeout_sec=0.005)
    try:
        spin_until(lambda: driver.rng is not None and driver.count_subscribers('/k1/odour') > 0
                   and fake.count_publishers('/k1/odour') > 0)
        # record what the node feeds its rig (the inputs of every sample, lost or not)
        rig_sample = driver.rig.sample
        driver.rig.sample = lambda c, t: inputs.append((c, t)) or rig_sample(c, t)
        for _ in range(150):
            world.step()
            stamp = to_time_msg(world.t)
            msg = odour_truth_msgs(world, ['k1'], stamp)[0]
            truths[round(world.t, 6)] = msg.concentration
            truth_pub.publish(msg)
            spin_until(lambda: driver.truth is not None and driver.truth.header.stamp == stamp)
            odom.publish(_odom(world, 'k1', stamp))
            clock.publish(Clock(clock=stamp))
            for _ in range(3):
                executor.spin_once(timeout_sec=0.002)
        spin_until(lambda: len(readings) >= len(inputs) - 2)
        assert len(inputs) > 20 and max(c for c, _ in inputs) > 1000.0
        # the node sampled the world's truth of the very sample time (no staleness) ...
        for c, t in inputs:
            assert c == truths[round(t, 6)]
        # ... and published what a headless OdourRig on the driver's stream gives for it
        rig = make_rig('odour', values, driver_generator(42, 'k1', 'odour_driver'))
        expected = {round(t, 6): rig.sample(truths[round(t, 6)], t) for _, t in inputs}
        assert len(readings) >= 20
        for m in readings:
            sample = expected[round(stamp_to_sec(m.header.stamp), 6)]
            assert (m.raw, m.raw_air, m.value, m.baseline_ready) == (
                sample.raw, sample.raw_air, sample.value, sample.ready)
        assert any(m.baseline_ready for m in readings)
    finally:
        executor.remove_node(driver)
        driver.destroy_node()
        fake.destroy_node()
        executor.shutdown()


def test_world_evaluates_odour_at_the_vehicles_sensor_height():
    """One place decides the sensor point: the vehicle option odour_sensor_height."""
    from plume_sim.core.world import World
    world = World.from_config({'scenario': 'wind_tunnel'}, [
        {'name': 'k1', 'platform': 'khepera3', 'start': {'x': 13.2, 'y': 1.9},
         'options': {'odour_sensor_height': 0.05}},
        {'name': 'k2', 'platform': 'khepera3', 'start': {'x': 13.2, 'y': 1.7}}], seed=3)
    for _ in range(100):
        world.step()
    np.testing.assert_array_equal(world.odour_sensor_point('k1'),
                                  world.pose('k1')[:3] + (0.0, 0.0, 0.05))
    np.testing.assert_array_equal(world.odour_sensor_point('k2'), world.pose('k2')[:3])
    points = np.array([world.odour_sensor_point('k1'), world.odour_sensor_point('k2')])
    np.testing.assert_array_equal(world.odour_concentration(['k1', 'k2']),
                                  world.concentration(points))
    with pytest.raises(ValueError, match='odour_sensor_height'):
        World.from_config({'scenario': 'wind_tunnel'}, [
            {'name': 'k1', 'platform': 'khepera3', 'options': {'odour_sensor_height': 'low'}}])


@pytest.mark.ros
def test_sim_range_bearing_node_measures_through_the_worlds_line_of_sight(rclpy_context):
    """The node's conversion: world LineOfSight + poses -> rig -> RangeBearingArray; a robot
    hidden behind another (the world's cylinders) is not measured."""
    pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
    from plume_msgs.msg import WorldInfo
    from rclpy.parameter import Parameter

    from plume_sim.core.world import World
    from plume_sim.conversions import line_of_sight_msg, to_time_msg
    from sensor_drivers.nodes.sim_base import pose_of
    from sensor_drivers.nodes.sim_range_bearing_node import SimRangeBearingNode
    robots = [{'name': n, 'platform': 'khepera3', 'start': {'x': x, 'y': y}}
              for n, x, y in (('k1', 0.0, 0.0), ('k2', 1.0, 0.0), ('k3', 0.0, 2.0),
                              ('k4', 3.0, 0.0))]
    world = World.from_config({'scenario': 'wind_tunnel'}, robots, seed=1)
    assert not world.line_of_sight('k1', 'k4') and world.line_of_sight('k1', 'k3')
    driver = SimRangeBearingNode(context=rclpy_context, namespace='k1', parameter_overrides=[
        Parameter('seed', value=5)])
    published = []
    driver.publisher.publish = published.append
    try:
        names = world.robot_names
        driver._on_info(WorldInfo(seed=1, robot_ids=names))
        stamp = to_time_msg(world.t)
        driver._on_odom(_odom(world, 'k1', stamp))
        for number, name in enumerate(names[1:], start=1):
            driver._on_neighbour(name, number, _odom(world, name, stamp))
        driver._on_sight(line_of_sight_msg(world, 'k1', stamp))
        assert driver.ready()
        for k in range(20):
            driver.sample(0.1 * k)
        rig = make_rig('range_bearing', {}, driver_generator(5, 'k1', 'range_bearing_driver'))
        # the poses as the node reads them from Odometry (yaw through the quaternion)
        neighbours = {n: (i, pose_of(_odom(world, n, stamp))) for i, n in enumerate(names)
                      if n != 'k1'}
        visible = {n: world.line_of_sight('k1', n) for n in neighbours}
        own = pose_of(_odom(world, 'k1', stamp))
        for k, msg in enumerate(published):
            expected = rig.sample(own, neighbours, visible, 0.1 * k)
            got = [(m.neighbour_id, m.neighbour_number, m.range, m.bearing, m.elevation,
                    m.range_variance, m.bearing_variance) for m in msg.measurements]
            assert got == [dataclasses.astuple(s) for s in expected]
            assert [m.neighbour_id for m in msg.measurements] == ['k2', 'k3']
        assert len(published) == 20
    finally:
        driver.destroy_node()
