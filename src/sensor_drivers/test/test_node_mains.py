"""Every driver module's ``main`` (``python -m`` / ``ros2 run``) starts its node, reports on
/diagnostics and stops cleanly with exit code 0 on SIGINT (``common.run_node``)."""

import pathlib

import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from plume_bringup.testing import spin_until, start_process, stop_process  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.slow]

NODES = pathlib.Path(__file__).resolve().parents[1] / 'sensor_drivers' / 'nodes'
MODULES = sorted(p.stem for p in NODES.glob('*_node.py') if p.stem != 'wind_calibration_node')


@pytest.mark.parametrize('module', MODULES)
def test_main_runs_and_stops_on_sigint(module, ros_env, rclpy_context, tmp_path):
    args = ['-m', f'sensor_drivers.nodes.{module}', '--ros-args', '-r', '__ns:=/mainbot',
            '-p', 'diagnostic_period:=0.2']
    if module.startswith('serial_'):
        args += ['-p', 'port:=loop://']          # a pyserial loopback stands in for the device
    if module == 'emulated_board_node':
        args += ['-p', f'link_path:={tmp_path / "pty"}']
    proc = start_process(args, ros_env, str(tmp_path / 'node.log'))
    node = rclpy.create_node('main_probe', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    seen = []
    node.create_subscription(DiagnosticArray, '/diagnostics',
                             lambda m: seen.extend(s.name for s in m.status
                                                   if s.name.startswith('mainbot/')), 10)
    try:
        assert spin_until(executor, lambda: bool(seen) or proc.poll() is not None, 30.0), \
            (tmp_path / 'node.log').read_text()[-2000:]
        assert proc.poll() is None, (tmp_path / 'node.log').read_text()[-2000:]
    finally:
        code = stop_process(proc)
        executor.shutdown()
        node.destroy_node()
    assert code == 0, (tmp_path / 'node.log').read_text()[-2000:]
