"""Marine sim drivers next to the world node: salinity probe on the world's salinity truth
with the (25.1) half-normal noise, GPS/compass from ground truth."""

import math

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
pytest.importorskip('plume_sim.world_node')
pytest.importorskip('plume_bringup.robot_host')

from nav_msgs.msg import Odometry  # noqa: E402
from plume_bringup.testing import spin_until, start_process, stop_process  # noqa: E402
from plume_msgs.msg import CompassHeading, SalinityReading  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import NavSatFix  # noqa: E402

from sensor_drivers.core.sim_models import geodetic_to_enu  # noqa: E402
from sensor_drivers.nodes.common import (RELIABLE_QOS, SENSOR_QOS, stamp_to_sec,  # noqa: E402
                                         yaw_from_quaternion)

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_salinity_and_gps_drivers_in_the_marine_world(rclpy_context, ros_env, tmp_path):
    world = start_process(
        ['-m', 'plume_sim.world_node', '--ros-args', '-p', 'scenario:=freshwater_plume',
         '-p', 'robots:=["sd_asv medusa 90.0 20.0 0.0 0.5"]', '-p', 'seed:=4',
         '-p', 'real_time_factor:=4.0'], ros_env, str(tmp_path / 'world.log'))
    host = start_process(
        ['-m', 'plume_bringup.robot_host', '--nodes',
         'sensor_drivers.nodes.sim_salinity_node,sensor_drivers.nodes.sim_gps_compass_node',
         '--ros-args', '-r', '__ns:=/sd_asv', '-p', 'use_sim_time:=true',
         '-p', 'robot_id:=sd_asv'], ros_env, str(tmp_path / 'host.log'))
    node = rclpy.create_node('observer', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    probe, truth, fixes, compass, odom = [], [], [], [], []
    node.create_subscription(SalinityReading, '/sd_asv/salinity', probe.append, SENSOR_QOS)
    node.create_subscription(SalinityReading, '/sd_asv/ground_truth/salinity', truth.append,
                             RELIABLE_QOS)
    node.create_subscription(NavSatFix, '/sd_asv/gps/fix', fixes.append, SENSOR_QOS)
    node.create_subscription(CompassHeading, '/sd_asv/compass', compass.append, SENSOR_QOS)
    node.create_subscription(Odometry, '/sd_asv/ground_truth/odom', odom.append, RELIABLE_QOS)
    try:
        ok = spin_until(executor, lambda: len(probe) >= 300 and len(fixes) >= 20, 90.0)
        logs = '\n'.join(f'--- {p.name}\n{p.read_text()[-1500:]}' for p in tmp_path.glob('*.log'))
        assert ok, f'{len(probe)} salinity, {len(fixes)} fixes\n{logs}'
        truth_t = np.array([stamp_to_sec(m.header.stamp) for m in truth])
        truth_s = np.array([m.salinity for m in truth])
        excess = []
        for msg in probe:
            # the probe sampled the latest truth it had: the one stamped at or just before
            # its own stamp, or the one before if that had not arrived yet; only use samples
            # where both agree (a steady patch), so the pairing cannot matter
            k = int(np.searchsorted(truth_t, stamp_to_sec(msg.header.stamp), 'right')) - 1
            if k >= 1 and abs(truth_s[k] - truth_s[k - 1]) < 0.01 and truth_s[k] < 34.5:
                excess.append(msg.salinity - truth_s[k])
        excess = np.array(excess)
        assert len(excess) >= 50, 'the vehicle should sit in a steady part of the plume'
        # (25.1) half-normal noise: never below the truth, mean sigma sqrt(2/pi) = 0.080 ppt
        assert np.min(excess) >= -0.01
        assert np.mean(excess) == pytest.approx(0.1 * math.sqrt(2 / math.pi), rel=0.25)
        # GPS back to map coordinates within a few centimetres of the truth
        pose = odom[-1].pose.pose
        x, y = geodetic_to_enu(fixes[-1].latitude, fixes[-1].longitude, 38.7, -9.3)
        assert math.hypot(x - pose.position.x, y - pose.position.y) < 0.15
        assert abs(math.remainder(compass[-1].heading - yaw_from_quaternion(pose.orientation),
                                  2 * math.pi)) < 0.05
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
        stop_process(host)
        stop_process(world)
