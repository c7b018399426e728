"""Drivers under flood and bad inputs: diagnostics keep their period, rejects are counted.

- every serial driver flooded over a local socket (as fast as the socket delivers, valid frames
  among garbage): ``/diagnostics`` keeps arriving at its period, the receive queue stays
  bounded and drops are counted, valid records still come through;
- ``serial_base_node``'s command inputs (NaN, inf, huge, stale, future): the node lives, never
  writes a NaN-derived command, counts every reject by reason;
- the simulated drivers' truth inputs, same faults;
- simulated drivers at their configured rate in sim time while ``/clock`` jumps.
"""

import math
import socket
import struct
import threading

import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from plume_bringup.testing import spin_until  # noqa: E402
from plume_msgs.msg import OdourConcentration, OdourReading, WorldInfo  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from sensor_drivers.core.base import BASE_ENCODERS, BASE_SPEED  # noqa: E402
from sensor_drivers.core.framing import FrameDecoder, encode_frame, encode_sentence  # noqa
from sensor_drivers.core.records import OdourVoc, record_frame  # noqa: E402
from sensor_drivers.core.wind_estimator import ThermistorRingModel  # noqa: E402
from sensor_drivers.emulator import (IrBoardEmulator, PtyDevice,  # noqa: E402
                                     WindBoardEmulator)
from sensor_drivers.nodes.common import (LATCHED_QOS, RELIABLE_QOS, SENSOR_QOS,  # noqa: E402
                                         sec_to_stamp, stamp_to_sec)

pytestmark = pytest.mark.ros

PERIOD = 0.25   # s, diagnostics period of the drivers under test


def _params(**values):
    return [Parameter(k, value=v) for k, v in values.items()]


def _status(array):
    return {kv.key: kv.value for kv in array.status[0].values}


class _Listener:
    """Executor with the driver and a listener node recording /diagnostics of the driver."""

    def __init__(self, context, driver):
        self.executor = SingleThreadedExecutor(context=context)
        self.driver = driver
        self.node = rclpy.create_node('hardening_listener', context=context)
        self.executor.add_node(driver)
        self.executor.add_node(self.node)
        self.diagnostics = []
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag,
                                      RELIABLE_QOS)

    def _on_diag(self, msg):
        if msg.status and msg.status[0].name == self.driver.diagnostics.name:
            self.diagnostics.append(msg)

    def until(self, predicate, timeout=20.0):
        return spin_until(self.executor, predicate, timeout)

    def last(self):
        return _status(self.diagnostics[-1]) if self.diagnostics else {}

    def close(self):
        self.executor.remove_node(self.driver)
        self.driver.destroy_node()
        self.node.destroy_node()
        self.executor.shutdown()


# ---- flood ---------------------------------------------------------------------------------

def _ring_frames(k):
    board = WindBoardEmulator(ThermistorRingModel(np.random.default_rng(1)))
    return b''.join(board.frame(0.5, 1.0) for _ in range(k))


def _encoder_frames(k):
    return b''.join(encode_frame(BASE_ENCODERS, i % 256, struct.pack('<Iii', 100 * i, 1000 * i,
                                                                     2000 * i))
                    for i in range(k))


FLOOD_CASES = {
    'salinity': ('serial_salinity_node', 'SerialSalinityNode', {},
                 lambda k: encode_sentence('SAL', ['1', '34.500', '15.20', '4.2100']) * k),
    'base': ('serial_base_node', 'SerialBaseNode', {}, _encoder_frames),
    'modem': ('serial_modem_node', 'SerialModemNode', {'role': 'master'},
              lambda k: b'\x01\x02\x03\x04' * k),
    'ir': ('serial_range_bearing_node', 'SerialRangeBearingNode', {'rate': 20.0},
           lambda k: IrBoardEmulator().frame(2, 1.2, 0.3) * k),
    'wind': ('serial_wind_node', 'SerialWindNode', {}, _ring_frames),
    'gps': ('serial_gps_compass_node', 'SerialGpsCompassNode', {},
            lambda k: b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47'
                      b'\r\n' * k),
    'odour': ('serial_odour_node', 'SerialOdourNode', {'baseline_window': 0.0},
              lambda k: record_frame(OdourVoc(1, 1, (100, 0, 0), (0, 0, 0)), 1) * k),
}


class _FloodServer:
    """A local TCP device that streams ``pattern`` as fast as the socket takes it."""

    def __init__(self, pattern):
        self.pattern = pattern
        self.server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.server.bind(('127.0.0.1', 0))
        self.server.listen(1)
        self.server.settimeout(20.0)
        self.port = self.server.getsockname()[1]
        self.sent = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        try:
            connection, _ = self.server.accept()
        except OSError:
            return
        with connection:
            connection.settimeout(1.0)
            while not self.stop.is_set():
                try:
                    connection.sendall(self.pattern)
                except socket.timeout:
                    continue
                except OSError:
                    return
                self.sent += len(self.pattern)

    def close(self):
        self.stop.set()
        self.thread.join(timeout=5.0)
        self.server.close()


@pytest.mark.parametrize('case', sorted(FLOOD_CASES))
def test_flooded_serial_driver_keeps_its_diagnostics_period(case, rclpy_context):
    import importlib
    module, cls, extra, make = FLOOD_CASES[case]
    rng = np.random.default_rng(3)
    garbage = bytes(rng.integers(0, 256, 4096).astype(np.uint8))
    pattern = (make(40) + garbage) * 16
    flood = _FloodServer(pattern)
    node_class = getattr(importlib.import_module(f'sensor_drivers.nodes.{module}'), cls)
    queue_bytes = 1 << 18
    driver = node_class(context=rclpy_context, parameter_overrides=_params(
        port=f'socket://127.0.0.1:{flood.port}', robot_id='r1', diagnostic_period=PERIOD,
        rx_queue_bytes=queue_bytes, **extra))
    harness = _Listener(rclpy_context, driver)
    try:
        # the flood is on once the driver has taken in several times its queue
        assert harness.until(lambda: driver.link.counters['bytes_in'] > 4 * queue_bytes)
        start = len(harness.diagnostics)
        assert harness.until(lambda: len(harness.diagnostics) >= start + 12, 30.0)
        during = harness.diagnostics[start:]
        stamps = np.array([stamp_to_sec(d.header.stamp) for d in during])   # node clock
        intervals = np.diff(stamps)
        assert PERIOD * 0.5 <= intervals.mean() <= PERIOD * 1.5, intervals
        assert intervals.max() <= 4 * PERIOD, intervals          # never starved
        status = _status(during[-1])
        assert int(status['rx_peak_queued_bytes']) <= queue_bytes
        assert int(status['rx_dropped_bytes']) > 0               # dropped, and counted
        assert any('receive queue full' in d.status[0].message for d in during)
        assert any(float(_status(d)['rate_hz']) > 0 for d in during)   # records get through
        assert status['handler_errors'] == '0' and driver.link.connected
    finally:
        flood.close()
        harness.close()


# ---- serial drivers in sim time: receive stamps, staleness ---------------------------------

def test_serial_driver_stamps_at_receipt_and_goes_stale_in_sim_time(rclpy_context, tmp_path):
    from plume_msgs.msg import SalinityReading

    from sensor_drivers.nodes.serial_salinity_node import SerialSalinityNode
    device = PtyDevice(tmp_path / 'ttySAL')
    driver = SerialSalinityNode(context=rclpy_context, parameter_overrides=[
        Parameter('use_sim_time', value=True)] + _params(
        port=str(tmp_path / 'ttySAL'), diagnostic_period=PERIOD, stale_timeout=30.0))
    harness = _Listener(rclpy_context, driver)
    clock = harness.node.create_publisher(Clock, '/clock', 10)
    readings = []
    harness.node.create_subscription(SalinityReading, 'salinity', readings.append, SENSOR_QOS)
    t = [100.0]

    def tick(dt=0.05):
        t[0] = round(t[0] + dt, 6)
        clock.publish(Clock(clock=sec_to_stamp(t[0])))
        return False
    line = encode_sentence('SAL', ['1', '34.500', '15.20', '4.2100'])
    try:
        def started():
            tick()
            return (driver.link.connected and driver.now() > 100.0 and
                    driver.publisher.get_subscription_count() >= 1)
        assert harness.until(started)

        def arrived():
            tick()
            device.write(line)
            return bool(readings)
        assert harness.until(arrived)
        stamp = stamp_to_sec(readings[0].header.stamp)
        assert 100.0 < stamp <= t[0]                     # sim time at receipt
        # 30 s of sim time (far less wall time) with nothing but garbage: stale in the node
        # clock, long before it would be in wall time
        garbage = bytes(np.random.default_rng(2).integers(0, 256, 512).astype(np.uint8))

        def stale():
            tick(0.5)
            device.write(garbage.replace(b'$', b'x'))
            return (harness.diagnostics and
                    'no valid record' in harness.diagnostics[-1].status[0].message)
        assert harness.until(stale, 15.0)
        status = harness.last()
        assert float(status['last_record_age_s']) > 30.0
        assert harness.diagnostics[-1].status[0].level == b'\x01'
    finally:
        harness.close()
        device.close()


# ---- serial base: command inputs -----------------------------------------------------------

def _stamped(msg, t):
    if t is not None:
        msg.header.stamp = sec_to_stamp(t)
    return msg


def test_serial_base_rejects_bad_twists_and_never_writes_nan(rclpy_context, tmp_path):
    from geometry_msgs.msg import TwistStamped

    from sensor_drivers.nodes.serial_base_node import SerialBaseNode
    device = PtyDevice(tmp_path / 'ttyBASE')
    driver = SerialBaseNode(context=rclpy_context, parameter_overrides=_params(
        port=str(tmp_path / 'ttyBASE'), command_period=0.05, command_timeout=0.5,
        diagnostic_period=PERIOD))
    harness = _Listener(rclpy_context, driver)
    cmd = harness.node.create_publisher(TwistStamped, 'cmd_vel', RELIABLE_QOS)
    decoder = FrameDecoder()
    speeds = []

    def collect():
        for frame in decoder.feed(device.read()):
            assert frame.type == BASE_SPEED
            speeds.append(struct.unpack('<hh', frame.payload))

    def twist(v, omega, t=None):
        msg = TwistStamped()
        msg.twist.linear.x, msg.twist.angular.z = v, omega
        return _stamped(msg, t)
    try:
        assert harness.until(lambda: cmd.get_subscription_count() >= 1)
        cmd.publish(twist(0.1, 1.0))
        assert harness.until(lambda: collect() or (58, 142) in speeds)
        now = driver.now()
        bad = [twist(math.nan, 0.0), twist(0.1, math.inf), twist(-math.inf, math.nan),
               twist(1e300, 0.0), twist(0.0, -1e30), twist(0.2, 0.0, now - 100.0),
               twist(0.2, 0.0, now + 100.0)]
        for msg in bad:
            cmd.publish(msg)
        assert harness.until(lambda: collect() or int(harness.last().get('rejected', 0)) >= 7)
        status = harness.last()
        assert int(status['rejected_cmd_not_finite']) == 3
        assert int(status['rejected_cmd_out_of_range']) == 2
        assert int(status['rejected_stamp_stale']) == 1
        assert int(status['rejected_stamp_future']) == 1
        assert harness.diagnostics[-1].status[0].level == b'\x01'    # WARN: many rejects
        # the last good command stays in force until it times out, then a stop
        speeds.clear()
        assert harness.until(lambda: collect() or (speeds and speeds[-1] == (0, 0)))
        assert all(abs(left) <= 300 and abs(right) <= 300 for left, right in speeds)
        assert set(speeds) <= {(58, 142), (0, 0)}
        cmd.publish(twist(0.1, -1.0, driver.now()))
        assert harness.until(lambda: collect() or (142, 58) in speeds)
    finally:
        harness.close()
        device.close()


def test_serial_medusa_rejects_bad_references(rclpy_context, tmp_path):
    from plume_msgs.msg import SpeedHeadingReference

    from sensor_drivers.core.framing import LineDecoder
    from sensor_drivers.nodes.serial_base_node import SerialBaseNode
    device = PtyDevice(tmp_path / 'ttyNAV')
    driver = SerialBaseNode(context=rclpy_context, parameter_overrides=_params(
        port=str(tmp_path / 'ttyNAV'), platform='medusa', command_period=0.05,
        command_timeout=0.5, diagnostic_period=PERIOD))
    harness = _Listener(rclpy_context, driver)
    ref = harness.node.create_publisher(SpeedHeadingReference, 'reference', RELIABLE_QOS)
    lines = LineDecoder()
    written = []

    def collect():
        written.extend(lines.feed(device.read()))
    try:
        assert harness.until(lambda: ref.get_subscription_count() >= 1)
        for speed, heading, depth in ((math.nan, 0.0, 0.0), (1.0, math.inf, 0.0),
                                      (1.0, 0.0, 1e12), (1e300, 0.0, 0.0)):
            ref.publish(SpeedHeadingReference(speed=speed, heading=heading, depth=depth))
        ref.publish(SpeedHeadingReference(speed=1.0, heading=math.pi / 2, depth=2.0))
        assert harness.until(lambda: collect() or any(n == 'REF' for n, _ in written))
        assert harness.until(lambda: collect() or int(harness.last().get('rejected', 0)) >= 4)
        status = harness.last()
        assert int(status['rejected_reference_not_finite']) == 2
        assert int(status['rejected_reference_out_of_range']) == 2
        for name, fields in written:
            assert name == 'REF' and all(math.isfinite(float(f)) for f in fields)
        assert written[0][1] == ['1.000', '90.00', '2.00']
    finally:
        harness.close()
        device.close()


def test_serial_modem_rejects_bad_tx_frames(rclpy_context):
    from plume_msgs.msg import AcousticFrame

    from sensor_drivers.nodes.serial_modem_node import SerialModemNode
    driver = SerialModemNode(context=rclpy_context, parameter_overrides=_params(
        port='loop://', role='master', diagnostic_period=PERIOD))
    harness = _Listener(rclpy_context, driver)
    tx = harness.node.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
    try:
        assert harness.until(lambda: tx.get_subscription_count() >= 1)
        tx.publish(AcousticFrame(kind=9, payload=[1, 2, 3, 4]))
        tx.publish(AcousticFrame(kind=2, payload=[7] * 1000))
        tx.publish(AcousticFrame(kind=2, destination_id='x' * 500, payload=[1]))
        assert harness.until(lambda: int(harness.last().get('rejected', 0)) >= 3)
        status = harness.last()
        assert (status['rejected_frame_kind'], status['rejected_frame_too_long'],
                status['rejected_frame_destination']) == ('1', '1', '1')
    finally:
        harness.close()


# ---- simulated drivers ---------------------------------------------------------------------

class _FakeWorld:
    """/clock, /world/info, odometry and odour truth for one robot ``k1``."""

    def __init__(self, context, driver, dt=0.032):
        self.executor = SingleThreadedExecutor(context=context)
        self.node = rclpy.create_node('fake_world', context=context)
        self.driver = driver
        self.executor.add_node(self.node)
        self.executor.add_node(driver)
        self.clock = self.node.create_publisher(Clock, '/clock', 10)
        info = self.node.create_publisher(WorldInfo, '/world/info', LATCHED_QOS)
        info.publish(WorldInfo(scenario='test', seed=7, robot_ids=['k1'], time_step=dt))
        self.odom = self.node.create_publisher(Odometry, '/k1/ground_truth/odom', RELIABLE_QOS)
        self.truth = self.node.create_publisher(OdourConcentration, '/k1/ground_truth/odour',
                                                RELIABLE_QOS)
        self.readings = []
        self.node.create_subscription(OdourReading, '/k1/odour', self.readings.append,
                                      SENSOR_QOS)
        self.diagnostics = []
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append,
                                      RELIABLE_QOS)
        self.dt = dt
        self.t = 0.0

    def step(self, clock=True, odom=None, truth=None):
        self.t = round(self.t + self.dt, 9)
        odom = odom if odom is not None else self.pose(self.t)
        self.odom.publish(odom)
        self.truth.publish(truth if truth is not None else OdourConcentration(
            header=odom.header, robot_id='k1', concentration=0.5))
        if clock:
            self.clock.publish(Clock(clock=sec_to_stamp(self.t)))
        # the odour truth is kept at depth 1: take every message before the next step
        for _ in range(8):
            self.executor.spin_once(timeout_sec=0.002)

    def pose(self, t, x=0.0):
        odom = Odometry()
        odom.header.stamp = sec_to_stamp(t)
        odom.pose.pose.position.x = x
        odom.pose.pose.orientation.w = 1.0
        return odom

    def run_until(self, predicate, wall_timeout=30.0, **step):
        import time
        deadline = time.monotonic() + wall_timeout
        while not predicate():
            assert time.monotonic() < deadline, (
                'the driver never produced output', self.status() and str(_status(self.status())))
            self.step(**step)

    def status(self):
        mine = [d for d in self.diagnostics if d.status and
                d.status[0].name == self.driver.diagnostics.name]
        return mine[-1] if mine else None

    def close(self):
        self.executor.remove_node(self.driver)
        self.driver.destroy_node()
        self.node.destroy_node()
        self.executor.shutdown()


def _sim_params(**values):
    return [Parameter('use_sim_time', value=True)] + _params(**values)


@pytest.mark.parametrize('clock_every', [1, 3])
def test_sim_odour_publishes_its_configured_rate_in_sim_time(clock_every, rclpy_context):
    from sensor_drivers.nodes.sim_odour_node import SimOdourNode
    driver = SimOdourNode(context=rclpy_context, namespace='k1',
                          parameter_overrides=_sim_params(rate=20.0, diagnostic_period=1.0))
    world = _FakeWorld(rclpy_context, driver)
    try:
        world.run_until(lambda: len(world.readings) >= 2)
        start, t0 = len(world.readings), world.t
        k = 0
        # 20 s of sim time in 32 ms steps; /clock only every ``clock_every`` steps, as when
        # a busy executor loses clock updates (depth 1)
        while world.t < t0 + 20.0:
            k += 1
            world.step(clock=k % clock_every == 0)
        world.run_until(lambda: world.status() is not None and
                        float(_status(world.status())['rate_hz']) > 0)
        stamps = [stamp_to_sec(m.header.stamp) for m in world.readings[start:]]
        in_window = [s for s in stamps if t0 < s <= t0 + 20.0]
        assert len(in_window) == pytest.approx(400, rel=0.1)
        assert all(b > a for a, b in zip(stamps, stamps[1:]))        # instants, in order
        assert float(_status(world.status())['rate_hz']) == pytest.approx(20.0, rel=0.1)
        assert world.status().status[0].level == b'\x00'
    finally:
        world.close()


def test_sim_odour_rejects_bad_truths_and_keeps_finite_outputs(rclpy_context):
    from sensor_drivers.nodes.sim_odour_node import SimOdourNode
    driver = SimOdourNode(context=rclpy_context, namespace='k1',
                          parameter_overrides=_sim_params(rate=20.0, diagnostic_period=0.5))
    world = _FakeWorld(rclpy_context, driver)
    try:
        world.run_until(lambda: len(world.readings) >= 2)
        bad_truths = [math.nan, math.inf, -math.inf, 1e300]
        for value in bad_truths:
            header = world.pose(world.t + world.dt).header
            world.step(truth=OdourConcentration(header=header, robot_id='k1',
                                                concentration=value))
        for stamp in (world.t - 100.0, world.t + 100.0):
            header = world.pose(stamp).header
            world.step(truth=OdourConcentration(header=header, robot_id='k1',
                                                concentration=0.5))
        for x in (math.nan, math.inf, 1e300):
            world.step(odom=world.pose(world.t + world.dt, x=x))
        world.run_until(lambda: world.status() is not None and
                        int(_status(world.status()).get('rejected', 0)) >= 9)
        status = _status(world.status())
        assert int(status['rejected_odour_not_finite']) == 3
        assert int(status['rejected_odour_out_of_range']) == 1
        assert int(status['rejected_stamp_stale']) == 1
        assert int(status['rejected_stamp_future']) == 1
        assert int(status['rejected_pose_not_finite']) == 2
        assert int(status['rejected_pose_out_of_range']) == 1
        assert all(math.isfinite(m.raw) and math.isfinite(m.value) for m in world.readings)
        count = len(world.readings)
        world.run_until(lambda: len(world.readings) > count + 5)      # still sampling
    finally:
        world.close()
