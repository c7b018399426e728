"""The sim drivers as the launcher runs them: one robot_host process per robot (namespace,
use_sim_time, shared ``/**`` parameters), next to the world node; every driver publishes."""

import pathlib

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
pytest.importorskip('plume_sim.world_node')
pytest.importorskip('plume_bringup.robot_host')

import yaml  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from plume_bringup.testing import spin_until, start_process, stop_process  # noqa: E402
from plume_msgs.msg import OdourReading, RangeBearingArray, WindReading  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from sensor_drivers.nodes.common import RELIABLE_QOS, SENSOR_QOS  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]
CONFIG = pathlib.Path(__file__).resolve().parents[3] / 'config' / 'params'
DRIVERS = ','.join(f'sensor_drivers.nodes.{m}' for m in (
    'sim_wind_node', 'sim_odour_node', 'sim_range_bearing_node'))


def test_sim_drivers_in_robot_hosts_next_to_the_world(rclpy_context, ros_env, tmp_path):
    world = start_process(
        ['-m', 'plume_sim.world_node', '--ros-args', '-p', 'scenario:=wind_tunnel',
         '-p', 'robots:=["rh1 khepera3 11.0 1.9 0.0 0.0", "rh2 khepera3 11.0 1.5 0.0 0.0"]',
         '-p', 'seed:=5', '-p', 'real_time_factor:=2.0'],
        ros_env, str(tmp_path / 'world.log'))
    hosts = []
    for index, robot in enumerate(('rh1', 'rh2')):
        params = tmp_path / f'{robot}.yaml'
        params.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
            'robot_id': robot, 'seed': 5 + 1000 * (1 + index), 'team': ['rh1', 'rh2']}}}))
        hosts.append(start_process(
            ['-m', 'plume_bringup.robot_host', '--nodes', DRIVERS, '--ros-args',
             '-r', f'__ns:=/{robot}', '-p', 'use_sim_time:=true',
             '--params-file', str(CONFIG / 'drivers_sim.yaml'),
             '--params-file', str(CONFIG / 'drivers_tunnel.yaml'),
             '--params-file', str(params)], ros_env, str(tmp_path / f'{robot}.log')))
    node = rclpy.create_node('observer', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    wind, odour, ranges, diagnostics = [], [], [], {}
    node.create_subscription(WindReading, '/rh1/wind', wind.append, SENSOR_QOS)
    node.create_subscription(OdourReading, '/rh1/odour', odour.append, SENSOR_QOS)
    node.create_subscription(RangeBearingArray, '/rh1/range_bearing', ranges.append, SENSOR_QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: diagnostics.update(
        {s.name: s for s in m.status}), RELIABLE_QOS)
    try:
        def all_published():
            return (len(wind) >= 150 and any(m.value > 0 for m in odour) and
                    len(ranges) >= 20 and len(diagnostics) >= 6)
        ok = spin_until(executor, all_published, 60.0)
        logs = '\n'.join(f'--- {p.name}\n{p.read_text()[-1500:]}' for p in tmp_path.glob('*.log'))
        assert ok, f'{len(wind)} wind, {len(odour)} odour, {len(ranges)} IR, ' \
            f'{sorted(diagnostics)}\n{logs}'
        measurement = next(a for a in ranges if a.measurements).measurements[0]
        assert measurement.neighbour_id == 'rh2'
        assert 0.2 < measurement.range < 0.7          # 0.4 m apart, 10 % noise
        assert wind[-1].robot_id == 'rh1' and abs(wind[-1].direction) < 0.5  # wind from ahead
        assert {'rh1/wind_driver', 'rh1/odour_driver', 'rh1/range_bearing_driver',
                'rh2/wind_driver'} <= set(diagnostics)
        # the parameter files apply through /**/<node>: IR boards at 5 Hz (tunnel), wind with
        # the real board's directional noise only: std 0.11 rad
        stamps = np.array([a.header.stamp.sec + 1e-9 * a.header.stamp.nanosec for a in ranges])
        assert np.median(np.diff(stamps)) == pytest.approx(0.2, abs=0.02)
        directions = np.array([m.direction for m in wind])
        assert np.std(directions) == pytest.approx(0.11, rel=0.25)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
        for host in hosts:
            stop_process(host)
        stop_process(world)
