"""Serial driver nodes against emulated devices on ptys: exact decode, bad frames, replug."""

import math

import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('plume_msgs.msg', reason='needs the colcon install (tools/with_env.sh)')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from plume_bringup.testing import spin_until  # noqa: E402
from plume_msgs.msg import (AcousticFrame, AcousticRange, OdourReading,  # noqa: E402
                            RangeBearingArray, WindReading)
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from sensor_drivers.core.framing import FrameDecoder, encode_sentence  # noqa: E402
from sensor_drivers.core.records import (CMD_PUMP, CMD_STREAM, OdourVoc,  # noqa: E402
                                         record_frame)
from sensor_drivers.core.sim_models import wrap_angle  # noqa: E402
from sensor_drivers.core.wind_estimator import ThermistorRingModel  # noqa: E402
from sensor_drivers.emulator import (IrBoardEmulator, PtyDevice,  # noqa: E402
                                     WindBoardEmulator)
from sensor_drivers.nodes.common import RELIABLE_QOS, SENSOR_QOS  # noqa: E402

pytestmark = pytest.mark.ros


class _Harness:
    """Executor + listener node collecting messages."""

    def __init__(self, context, driver):
        self.executor = SingleThreadedExecutor(context=context)
        self.driver = driver
        self.listener = rclpy.create_node('listener', context=context)
        self.executor.add_node(driver)
        self.executor.add_node(self.listener)
        self.received = {}
        self.diagnostics = []
        self.listener.create_subscription(DiagnosticArray, '/diagnostics',
                                          self.diagnostics.append, RELIABLE_QOS)

    def listen(self, msg_type, topic, qos=SENSOR_QOS):
        self.received[topic] = []
        self.listener.create_subscription(msg_type, topic, self.received[topic].append, qos)
        return self.received[topic]

    def until(self, predicate, timeout=10.0):
        return spin_until(self.executor, predicate, timeout)

    def ready(self, *publishers):
        """Wait until the device is open (pyserial flushes input on open) and every
        publisher has matched the listener (volatile QoS drops earlier messages)."""
        return self.until(lambda: self.driver.link.connected and all(
            p.get_subscription_count() >= 1 for p in publishers))

    def last_status(self):
        return {kv.key: kv.value for kv in self.diagnostics[-1].status[0].values}

    def close(self):
        self.executor.remove_node(self.driver)
        self.driver.destroy_node()
        self.listener.destroy_node()
        self.executor.shutdown()


def _overrides(**values):
    return [Parameter(k, value=v) for k, v in values.items()]


def test_serial_odour_decodes_counts_bad_frames_and_survives_replug(rclpy_context, tmp_path):
    from sensor_drivers.nodes.serial_odour_node import SerialOdourNode
    device = PtyDevice(tmp_path / 'ttyVOC')
    # the launcher passes mission hardware settings as <sensor>_port etc. (port stays unset)
    driver = SerialOdourNode(context=rclpy_context, parameter_overrides=_overrides(
        odour_port=str(tmp_path / 'ttyVOC'), baseline_window=0.0, robot_id='k1',
        reconnect_backoff_min=0.05, reconnect_backoff_max=0.2, diagnostic_period=0.2))
    harness = _Harness(rclpy_context, driver)
    readings = harness.listen(OdourReading, 'odour')
    try:
        # the driver starts the stream and sets the pump when it connects
        decoder = FrameDecoder()
        commands = []
        assert harness.until(lambda: commands.extend(decoder.feed(device.read())) or
                             len(commands) >= 2)
        assert [(c.type, c.payload) for c in commands] == [
            (CMD_STREAM, b'\x01\x32\x00'),           # enable, 50 ms
            (CMD_PUMP, b'\x01\x00\x00\x00')]        # middle pump, full speed
        assert harness.ready(driver.publisher)
        frame = record_frame(OdourVoc(10, 7, (18234, 5, 6), (4096, 0, 4096)), 1)
        device.write(frame)
        assert harness.until(lambda: len(readings) >= 1)
        msg = readings[0]
        assert (msg.raw, msg.raw_air, msg.value, msg.baseline_ready) == (18234.0, 0.0,
                                                                         18234.0, True)
        assert msg.pump_state == 255 and msg.robot_id == 'k1' and msg.mpn == 'MiCS-5521'
        # three corrupted frames: one bit flipped, truncated, garbage
        corrupted = bytearray(frame)
        corrupted[5] ^= 0x10
        device.write(bytes(corrupted) + frame[:6] + b'\x00' + b'\x13\x37\x00')
        device.write(record_frame(OdourVoc(11, 8, (100, 0, 0), (0, 0, 0)), 2))
        assert harness.until(lambda: len(readings) >= 2)
        assert readings[1].raw == 100.0
        assert harness.until(lambda: harness.diagnostics and
                             harness.last_status().get('bad_frames') == '3')
        # unplug: diagnostics go to ERROR; replug: readings resume
        device.unplug()
        assert harness.until(lambda: harness.diagnostics and
                             harness.diagnostics[-1].status[0].level == b'\x02')
        device.replug()
        count = len(readings)

        def resumed():
            device.write(record_frame(OdourVoc(12, 9, (2000, 0, 0), (0, 0, 0)), 3))
            return len(readings) > count
        assert harness.until(resumed, 10.0)
        assert readings[-1].raw == 2000.0
        assert int(harness.last_status().get('connects', '0')) >= 1
        assert harness.until(lambda: int(harness.last_status()['connects']) == 2)
        assert int(harness.last_status()['disconnects']) == 1
    finally:
        harness.close()
        device.close()


def test_serial_wind_with_calibration_and_nmea_lines(rclpy_context, tmp_path, rng):
    from sensor_drivers.core.wind_estimator import WindCalibrationRecorder
    from sensor_drivers.nodes.serial_wind_node import SerialWindNode
    ring = ThermistorRingModel(rng, noise=5.0)
    recorder = WindCalibrationRecorder(samples_per_direction=10, settle_s=0.0)
    heading, t = 0.0, 0.0
    while not recorder.done:  # ideal turntable: the heading follows the command exactly
        omega = recorder.step(t, heading, ring.raw(wrap_angle(math.pi - heading), 1.0))
        heading += omega * 0.05
        t += 0.05
    recorder.result().save(tmp_path / 'wind.cal')
    device = PtyDevice(tmp_path / 'ttyWIND')
    driver = SerialWindNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyWIND'), calibration_file=str(tmp_path / 'wind.cal'),
        robot_id='k2'))
    harness = _Harness(rclpy_context, driver)
    readings = harness.listen(WindReading, 'wind')
    board = WindBoardEmulator(ring)
    try:
        assert harness.ready(driver.publisher)
        truths = [0.3, -2.0, 2.9]
        for truth in truths:
            device.write(board.frame(truth, 1.0))
        assert harness.until(lambda: len(readings) >= 3)
        for truth, msg in zip(truths, readings):
            assert abs(wrap_angle(msg.direction - truth)) < math.radians(8)
            assert len(msg.thermistor_raw) == 6 and math.isnan(msg.speed)
    finally:
        harness.close()
        device.close()


def test_serial_ir_board_publishes_cycles(rclpy_context, tmp_path):
    from sensor_drivers.nodes.serial_range_bearing_node import SerialRangeBearingNode
    device = PtyDevice(tmp_path / 'ttyRAB')
    driver = SerialRangeBearingNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyRAB'), robot_ids=['', 'k1', 'k2', 'k3'], robot_id='k1',
        rate=20.0))
    harness = _Harness(rclpy_context, driver)
    arrays = harness.listen(RangeBearingArray, 'range_bearing')
    board = IrBoardEmulator()
    try:
        def seen():
            device.write(board.frame(2, 0.8, 0.5) + board.frame(3, 1.6, -2.0))
            return any(len(a.measurements) == 2 for a in arrays)
        assert harness.until(seen)
        full = next(a for a in arrays if len(a.measurements) == 2)
        by_name = {m.neighbour_id: m for m in full.measurements}
        assert by_name['k2'].range == pytest.approx(0.8, abs=0.01)
        assert by_name['k2'].bearing == pytest.approx(0.5, abs=0.01)
        assert by_name['k3'].range == pytest.approx(1.6, abs=0.01)
        assert by_name['k3'].neighbour_number == 3
    finally:
        harness.close()
        device.close()


def test_serial_modem_master_ranging(rclpy_context, tmp_path):
    from sensor_drivers.nodes.serial_modem_node import SerialModemNode
    device = PtyDevice(tmp_path / 'ttyMODEM')
    driver = SerialModemNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyMODEM'), role='master', robot_id='auv', reply_wait=0.5))
    harness = _Harness(rclpy_context, driver)
    ranges = harness.listen(AcousticRange, 'modem/range', RELIABLE_QOS)
    tx = harness.listener.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
    try:
        assert harness.ready(driver.range_pub) and harness.until(
            lambda: tx.get_subscription_count() >= 1)
        written = bytearray()

        def request_written():
            if not written:
                tx.publish(AcousticFrame(destination_id='leader_a', kind=0,
                                         payload=[0x21, 0x3C, 0x00, 0x05]))
            written.extend(device.read())
            return written.endswith(b'rng\n')
        assert harness.until(request_written)
        assert bytes(written) == b'\x21\x3c\x00\x05rng\n'
        device.write(b'Range=42.17m\r\n')
        assert harness.until(lambda: len(ranges) == 1)
        assert ranges[0].range == pytest.approx(42.17)
        assert ranges[0].responder_id == 'leader_a' and not ranges[0].has_heading
        assert ranges[0].travel_time == pytest.approx(42.17 / 1500.0)
    finally:
        harness.close()
        device.close()


def test_nmea_gps_line_on_serial(rclpy_context, tmp_path):
    from plume_msgs.msg import CompassHeading
    from sensor_msgs.msg import NavSatFix

    from sensor_drivers.nodes.serial_gps_compass_node import SerialGpsCompassNode
    device = PtyDevice(tmp_path / 'ttyGPS')
    driver = SerialGpsCompassNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyGPS'), robot_id='leader_a'))
    harness = _Harness(rclpy_context, driver)
    fixes = harness.listen(NavSatFix, 'gps/fix')
    headings = harness.listen(CompassHeading, 'compass')
    try:
        assert harness.ready(driver.fix_publisher, driver.compass_publisher)
        device.write(b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n'
                     b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*48\r\n' +
                     encode_sentence('HEHDT', ['90.0', 'T']))
        assert harness.until(lambda: fixes and headings)
        assert fixes[0].latitude == pytest.approx(48 + 7.038 / 60)
        assert headings[0].heading == pytest.approx(0.0, abs=1e-9)  # east = map x
        assert harness.until(lambda: harness.diagnostics and
                             harness.last_status().get('bad_frames') == '1', 5.0)
    finally:
        harness.close()
        device.close()


def test_missing_device_reports_error_and_bad_port_names_the_field(rclpy_context, tmp_path):
    from sensor_drivers.nodes.serial_salinity_node import SerialSalinityNode
    from sensor_drivers.nodes.serial_wind_node import SerialWindNode
    with pytest.raises(ValueError, match='port'):
        SerialSalinityNode(context=rclpy_context,
                           parameter_overrides=_overrides(port='i2c:///dev/i2c-3'))
    with pytest.raises(ValueError, match='calibration_file'):
        SerialWindNode(context=rclpy_context, parameter_overrides=_overrides(
            port='loop://', calibration_file=str(tmp_path / 'missing.cal')))
    # an absent I2C bus: the driver runs, reports ERROR with open failures, never raises
    driver = SerialWindNode(context=rclpy_context, parameter_overrides=_overrides(
        wind_i2c_bus='/dev/i2c-99', diagnostic_period=0.2, reconnect_backoff_min=0.05,
        reconnect_backoff_max=0.1))
    harness = _Harness(rclpy_context, driver)
    try:
        assert harness.until(lambda: harness.diagnostics and
                             int(harness.last_status()['open_failures']) >= 2)
        status = harness.diagnostics[-1].status[0]
        assert status.level == b'\x02' and '/dev/i2c-99' in status.message
    finally:
        harness.close()


def _salinity_line(k):
    return encode_sentence('SAL', [k, '34.500', '15.20', '4.2100'])


def _encoder_frame(k):
    import struct

    from sensor_drivers.core.base import BASE_ENCODERS
    from sensor_drivers.core.framing import encode_frame
    return encode_frame(BASE_ENCODERS, k % 256, struct.pack('<Iii', 100 * k, 1000 * k, 2000 * k))


def _check_salinity(msg):
    assert (msg.salinity, msg.temperature) == pytest.approx((34.5, 15.2))


def _check_encoders(msg):
    # 1000 / 2000 ticks per 100 ms at 147816 ticks/m
    assert msg.left_increment == pytest.approx(1000 / 147816.0)
    assert msg.right_increment == pytest.approx(2000 / 147816.0)
    assert msg.interval == pytest.approx(0.1)


def _check_modem(msg):
    assert list(msg.payload) == [1, 2, 3, 4]


def _check_ir(msg):
    assert msg.measurements[0].range == pytest.approx(1.2, abs=0.01)


def _check_wind(msg):
    assert len(msg.thermistor_raw) == 6 and math.isnan(msg.direction)


def _check_gps(msg):
    assert msg.latitude == pytest.approx(48 + 7.038 / 60)
    assert msg.longitude == pytest.approx(11 + 31.0 / 60)


def _ir_frame(k):
    return IrBoardEmulator().frame(2, 1.2, 0.3)


def _wind_frame(k, _ring=[]):
    import numpy as np
    if not _ring:
        _ring.append(WindBoardEmulator(ThermistorRingModel(np.random.default_rng(1))))
    return _ring[0].frame(0.5, 1.0)


REPLUG_CASES = {
    'salinity': ('serial_salinity_node', 'SerialSalinityNode', 'salinity', 'SalinityReading',
                 _salinity_line, _check_salinity, {}),
    'base': ('serial_base_node', 'SerialBaseNode', 'wheel_encoders', 'WheelEncoders',
             _encoder_frame, _check_encoders, {}),
    'modem': ('serial_modem_node', 'SerialModemNode', 'modem/rx', 'AcousticFrame',
              lambda k: b'\x01\x02\x03\x04', _check_modem, {'role': 'master'}),
    'ir': ('serial_range_bearing_node', 'SerialRangeBearingNode', 'range_bearing',
           'RangeBearingArray', _ir_frame, _check_ir, {'rate': 20.0}),
    'wind': ('serial_wind_node', 'SerialWindNode', 'wind', 'WindReading', _wind_frame,
             _check_wind, {}),
    'gps': ('serial_gps_compass_node', 'SerialGpsCompassNode', 'gps/fix',
            'sensor_msgs.msg:NavSatFix',
            lambda k: b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n',
            _check_gps, {}),
}


@pytest.mark.parametrize('case', sorted(REPLUG_CASES))
def test_every_serial_driver_decodes_and_survives_replug(case, rclpy_context, tmp_path):
    import importlib

    import plume_msgs.msg
    module, cls, topic, msg_name, make, check, extra = REPLUG_CASES[case]
    node_class = getattr(importlib.import_module(f'sensor_drivers.nodes.{module}'), cls)
    device = PtyDevice(tmp_path / 'tty')
    driver = node_class(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'tty'), reconnect_backoff_min=0.05, reconnect_backoff_max=0.2,
        diagnostic_period=0.2, robot_id='r1', **extra))
    harness = _Harness(rclpy_context, driver)
    qos = RELIABLE_QOS if topic.startswith('modem') else SENSOR_QOS
    if ':' in msg_name:
        msg_module, _, msg_name = msg_name.partition(':')
        msg_type = getattr(importlib.import_module(msg_module), msg_name)
    else:
        msg_type = getattr(plume_msgs.msg, msg_name)
    received = harness.listen(msg_type, topic, qos)
    counter = iter(range(1, 10 ** 6))
    wanted = (lambda m: len(m.measurements) > 0) if case == 'ir' else (lambda m: True)

    def arrives():
        device.write(make(next(counter)))
        return any(wanted(m) for m in received)
    try:
        assert harness.until(arrives)
        check(next(m for m in received if wanted(m)))
        device.unplug()
        assert harness.until(lambda: int(harness.last_status().get('disconnects', 0)) >= 1
                             if harness.diagnostics else False)
        device.replug()
        received.clear()
        assert harness.until(arrives)
        check(next(m for m in received if wanted(m)))
        assert harness.until(lambda: int(harness.last_status()['connects']) == 2)
    finally:
        harness.close()
        device.close()


@pytest.mark.parametrize('case', ['salinity', 'modem', 'gps', 'base'])
def test_drivers_survive_garbage_and_count_it(case, rclpy_context, tmp_path):
    import importlib

    import numpy as np
    module, cls, topic, msg_name, make, check, extra = REPLUG_CASES[case]
    node_class = getattr(importlib.import_module(f'sensor_drivers.nodes.{module}'), cls)
    device = PtyDevice(tmp_path / 'tty')
    driver = node_class(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'tty'), diagnostic_period=0.2, robot_id='r1', **extra))
    harness = _Harness(rclpy_context, driver)
    rng = np.random.default_rng(5)
    try:
        assert harness.until(lambda: driver.link.connected)
        for _ in range(50):  # 20 kB of garbage with plenty of delimiters and '$'
            chunk = rng.integers(0, 256, 400).astype(np.uint8)
            chunk[rng.random(400) < 0.05] = 0
            chunk[rng.random(400) < 0.05] = ord('$')
            chunk[rng.random(400) < 0.05] = ord('\n')
            device.write(bytes(chunk))
        assert harness.until(lambda: harness.diagnostics and
                             int(harness.last_status()['bytes_in']) >= 20000)
        status = harness.last_status()
        assert int(status['bad_frames']) > 0 or case == 'modem'  # the modem has no framing
        assert status['handler_errors'] == '0'
        assert driver.link.connected
    finally:
        harness.close()
        device.close()


def test_serial_modem_slave_auto_reply(rclpy_context, tmp_path):
    from sensor_drivers.nodes.serial_modem_node import SerialModemNode
    device = PtyDevice(tmp_path / 'ttyMODEM')
    driver = SerialModemNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyMODEM'), role='slave', robot_id='leader_a', peer_id='auv'))
    harness = _Harness(rclpy_context, driver)
    heard = harness.listen(AcousticFrame, 'modem/rx', RELIABLE_QOS)
    tx = harness.listener.create_publisher(AcousticFrame, 'modem/tx', RELIABLE_QOS)
    try:
        assert harness.ready(driver.rx_pub) and harness.until(
            lambda: tx.get_subscription_count() >= 1)
        tx.publish(AcousticFrame(destination_id='auv', kind=1, payload=[0x61, 0x80, 0x40, 0]))
        assert harness.until(lambda: driver.core.armed_reply == b'\x61\x80\x40\x00')
        device.write(b'\x21\x3c\x00\x05')  # the follower's request block
        assert harness.until(lambda: len(heard) == 1)
        assert heard[0].kind == 0 and heard[0].source_id == 'auv'
        assert list(heard[0].payload) == [0x21, 0x3C, 0x00, 0x05]
        written = bytearray()
        assert harness.until(lambda: written.extend(device.read()) or len(written) >= 4)
        assert bytes(written) == b'\x61\x80\x40\x00'  # the armed reply, written at once
    finally:
        harness.close()
        device.close()


def test_serial_base_khepera_commands_and_stop_on_stale_command(rclpy_context, tmp_path):
    import struct

    from geometry_msgs.msg import TwistStamped

    from sensor_drivers.core.base import BASE_SPEED
    from sensor_drivers.nodes.serial_base_node import SerialBaseNode
    device = PtyDevice(tmp_path / 'ttyBASE')
    driver = SerialBaseNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyBASE'), command_period=0.05, command_timeout=0.3))
    harness = _Harness(rclpy_context, driver)
    cmd = harness.listener.create_publisher(TwistStamped, 'cmd_vel', RELIABLE_QOS)
    decoder = FrameDecoder()
    speeds = []

    def collect():
        for frame in decoder.feed(device.read()):
            assert frame.type == BASE_SPEED
            speeds.append(struct.unpack('<hh', frame.payload))
    try:
        assert harness.until(lambda: cmd.get_subscription_count() >= 1)
        twist = TwistStamped()
        twist.twist.linear.x, twist.twist.angular.z = 0.1, 1.0
        cmd.publish(twist)
        # v = 0.1 m/s, omega = 1 rad/s, l = 0.0841 m: wheels 0.0580 / 0.1420 m/s
        assert harness.until(lambda: collect() or (58, 142) in speeds)
        speeds.clear()
        assert harness.until(lambda: collect() or (speeds and speeds[-1] == (0, 0)))
    finally:
        harness.close()
        device.close()


def test_ir_emitter_names_from_the_launchers_team(rclpy_context, tmp_path):
    from sensor_drivers.nodes.serial_range_bearing_node import SerialRangeBearingNode
    driver = SerialRangeBearingNode(context=rclpy_context, parameter_overrides=_overrides(
        port='loop://', team=['k1', 'k2', 'k3'], robot_id='k2'))
    try:
        assert driver.name_of(0) == 'k1' and driver.name_of(2) == 'k3'
        assert driver.name_of(7) == 'robot7'
    finally:
        driver.destroy_node()


def test_serial_base_khepera_publishes_its_odometry_frame(rclpy_context, tmp_path):
    """REP 105 on hardware: the base's dead reckoning as <robot>/odom -> <robot>/base_link on
    /tf, the sensor frames on /tf_static (no map -> odom: a Khepera does not know where it
    started), and the frames of every transform connected."""
    import struct

    from plume_common import frames
    from plume_common.qos import LATCHED_QOS
    from tf2_msgs.msg import TFMessage

    from sensor_drivers.core.base import BASE_ENCODERS
    from sensor_drivers.core.framing import encode_frame
    from sensor_drivers.nodes.serial_base_node import SerialBaseNode
    device = PtyDevice(tmp_path / 'ttyBASE')
    driver = SerialBaseNode(context=rclpy_context, parameter_overrides=_overrides(
        port=str(tmp_path / 'ttyBASE'), robot_id='k7'))
    harness = _Harness(rclpy_context, driver)
    moving = harness.listen(TFMessage, '/tf', RELIABLE_QOS)
    static = harness.listen(TFMessage, '/tf_static', LATCHED_QOS)
    try:
        assert harness.until(lambda: driver.link.connected and static)
        # equal wheel travel: straight ahead along the start heading (odometry x)
        for k in range(1, 11):
            device.write(encode_frame(BASE_ENCODERS, k, struct.pack('<Iii', 100 * k, 1478 * k,
                                                                    1478 * k)))
        assert harness.until(lambda: len(moving) >= 9)
        last = moving[-1].transforms[0]
        assert (last.header.frame_id, last.child_frame_id) == ('k7/odom', 'k7/base_link')
        assert last.transform.translation.x == pytest.approx(0.09, abs=0.011)
        assert abs(last.transform.translation.y) < 1e-9
        parents = {t.child_frame_id: t.header.frame_id for t in static[0].transforms}
        assert 'k7/odom' not in parents and parents['k7/gps'] == 'k7/base_link'
        parents['k7/base_link'] = 'k7/odom'
        assert frames.frame_problems(parents, ['k7/modem'], root='k7/odom') == []
    finally:
        harness.close()
        device.close()
