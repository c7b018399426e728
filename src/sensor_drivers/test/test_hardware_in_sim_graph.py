"""A robot whose odour driver is the serial hardware driver, talking to an emulated VOC board
fed from the world's truth, inside the simulated graph (world node in its own process): the
controller's input (``odour``) matches the simulated driver's, reading for reading.
"""

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')
pytest.importorskip('plume_sim.world_node')

from plume_bringup.testing import spin_until, start_process, stop_process  # noqa: E402
from plume_msgs.msg import OdourReading  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from sensor_drivers.nodes.common import SENSOR_QOS, stamp_to_sec  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_serial_odour_driver_in_sim_graph_matches_sim_driver(rclpy_context, ros_env,
                                                             tmp_path):
    from sensor_drivers.nodes.emulated_board_node import EmulatedBoardNode
    from sensor_drivers.nodes.serial_odour_node import SerialOdourNode
    from sensor_drivers.nodes.sim_odour_node import SimOdourNode
    world = start_process(
        ['-m', 'plume_sim.world_node', '--ros-args', '-p', 'scenario:=wind_tunnel',
         '-p', 'robots:=["hw1 khepera3 10.7 1.9 0.0 0.0"]', '-p', 'seed:=3',
         '-p', 'real_time_factor:=2.0'],
        ros_env, str(tmp_path / 'world.log'))
    sim_time = [Parameter('use_sim_time', value=True)]
    link = str(tmp_path / 'ttyVOC')
    emulator = EmulatedBoardNode(context=rclpy_context, namespace='hw1', parameter_overrides=[
        *sim_time, Parameter('link_path', value=link), Parameter('rate', value=20.0),
        Parameter('counts_per_unit', value=5.0)])
    serial = SerialOdourNode(context=rclpy_context, namespace='hw1', parameter_overrides=[
        *sim_time, Parameter('port', value=link), Parameter('baseline_window', value=0.0),
        Parameter('counts_per_unit', value=5.0)])
    sim = SimOdourNode(context=rclpy_context, namespace='hw1',
                       cli_args=['--ros-args', '-r', 'odour:=odour_sim'],
                       parameter_overrides=[*sim_time, Parameter('rate', value=20.0)])
    listener = rclpy.create_node('listener', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    nodes = [emulator, serial, sim, listener]
    for node in nodes:
        executor.add_node(node)
    hardware, simulated = [], []
    listener.create_subscription(OdourReading, '/hw1/odour', hardware.append, SENSOR_QOS)
    listener.create_subscription(OdourReading, '/hw1/odour_sim', simulated.append, SENSOR_QOS)
    try:
        def plume_seen():
            return (sum(m.value > 1.0 for m in hardware) >= 150 and
                    sum(m.value > 1.0 for m in simulated) >= 150)
        assert spin_until(executor, plume_seen, 90.0), (
            f'{len(hardware)} hardware / {len(simulated)} sim readings; world log: '
            f'{(tmp_path / "world.log").read_text()[-2000:]}')
        assert hardware[-1].technology == OdourReading.TECHNOLOGY_MOX
        assert simulated[-1].technology == OdourReading.TECHNOLOGY_SIMULATED
        sim_t = np.array([stamp_to_sec(m.header.stamp) for m in simulated])
        sim_v = np.array([m.value for m in simulated])
        nearest = []
        for msg in hardware:
            t = stamp_to_sec(msg.header.stamp)
            k = int(np.argmin(np.abs(sim_t - t)))
            if abs(sim_t[k] - t) <= 0.1 and 4 <= k < len(sim_v) - 4:
                nearest.append((msg.value, k))
        assert len(nearest) >= 100
        hw = np.array([v for v, _ in nearest])
        assert np.max(hw) < 65535 / 5.0  # the emulated ADC did not saturate
        # same physics, same truth: on an idle machine the two series are equal up to the
        # 1/5 ADC quantisation once aligned for the pty + executor latency (measured: r =
        # 0.998, median |difference| 0.04 at a mean of 1348). On a loaded machine the serial
        # reading's stamp (when the driver processed it) jitters by a sample or two and the
        # two nodes may sample the truth of different world steps, so the bounds leave room.
        best = max(range(-4, 5), key=lambda lag: np.corrcoef(
            hw, [sim_v[k + lag] for _, k in nearest])[0, 1])
        aligned = np.array([sim_v[k + best] for _, k in nearest])
        # (loaded CI machines measured r = 0.928 and 0.942; a broken model gives r near 0)
        assert np.corrcoef(hw, aligned)[0, 1] > 0.9
        assert np.mean(hw) == pytest.approx(np.mean(aligned), rel=0.05)
        for q in (50, 90):
            assert np.percentile(hw, q) == pytest.approx(np.percentile(aligned, q), rel=0.08)
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        stop_process(world)
