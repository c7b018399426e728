"""Thermistor anemometer board over a serial bridge: raw NTCs -> host log-likelihood direction.

Reads WIND_RAW records (binary COBS+CRC16 frames, or ``$NTC`` lines with ``protocol: nmea``)
from ``port``; estimates the wind direction with the 64-direction calibration in
``calibration_file`` (format in ``sensor_drivers.core.wind_estimator``; record one with
``wind_calibration``). Without a calibration file, on-board WIND_DIR records are used if the
board sends them. Publishes ``wind`` (plume_msgs/WindReading, sensor data; ``speed`` NaN: the
board does not measure it) and ``/diagnostics``.
"""

from __future__ import annotations

from typing import Any, List, Optional
import math

from plume_common.guards import finite
from plume_msgs.msg import WindReading

from sensor_drivers.core.parsers import DeviceParser
from sensor_drivers.core.records import WindDir, WindRaw, stream_command
from sensor_drivers.core.sim_models import wrap_angle
from sensor_drivers.core.wind_estimator import WindCalibration, WindDirectionEstimator
from sensor_drivers.nodes.common import run_node, sec_to_stamp, SENSOR_QOS, SerialDriverNode


class SerialWindNode(SerialDriverNode):
    """Serial wind driver.

    Parameters (besides the transport ones of SerialDriverNode): ``protocol``
    (binary/nmea), ``calibration_file`` (path), ``sample_interval_ms`` (board stream period),
    ``mounting_offset`` (rad, board zero direction in the robot frame).
    """

    sensor_key = 'wind'

    i2c_device = 'wind'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('wind_driver', **kwargs)

    def configure(self) -> None:
        """Read the wind parameters (declared from the ROS-free table); load the calibration."""
        self.protocol = self.get_parameter('protocol').value
        self.interval_ms = int(self.get_parameter('sample_interval_ms').value)
        stream_command(0, True, self.interval_ms)  # validates the interval
        self.offset = float(self.get_parameter('mounting_offset').value)
        path = self.setting('calibration_file')
        self.estimator = WindDirectionEstimator(WindCalibration.load(path)) if path else None
        self._parser = DeviceParser('wind', self.protocol)
        self.publisher = self.create_publisher(WindReading, 'wind', SENSOR_QOS)

    def on_connect(self) -> bytes:
        """Start the board's raw stream (binary protocol only)."""
        if self.protocol == 'binary':
            return stream_command(0, True, self.interval_ms)
        return b''

    def on_bytes(self, data: bytes, t: float) -> None:
        """Decode records and publish readings, stamped at receipt ``t``."""
        for record in self.parser.feed(data):
            if isinstance(record, WindRaw) and self.estimator is not None:
                direction, variance, loglik = self.estimator.estimate(record.ntc)
                if not self.rejects.check(None if finite(direction, variance, loglik)
                                          else 'estimate_not_finite'):
                    continue
                self._publish(direction, variance, loglik, record.ntc, t)
            elif isinstance(record, WindDir) and self.estimator is None:
                self._publish(record.angle, 0.0, record.log_likelihood, (), t)
            elif isinstance(record, WindRaw):
                self._publish(math.nan, 0.0, 0.0, record.ntc, t)

    def _publish(self, direction: float, variance: float, loglik: float, raw,
                 t: float) -> None:
        msg = WindReading()
        msg.header.stamp = sec_to_stamp(t)
        msg.header.frame_id = f'{self.robot_id}/base_link'
        msg.robot_id = self.robot_id
        msg.direction = wrap_angle(direction + self.offset) if math.isfinite(direction) \
            else math.nan
        msg.direction_variance = float(variance)
        msg.speed, msg.speed_variance = math.nan, 0.0
        msg.log_likelihood = float(loglik)
        msg.thermistor_raw = [int(v) for v in raw]
        self.publisher.publish(msg)
        self.record_received(t)


def main(args: Optional[List[str]] = None) -> None:
    """Run the serial wind driver."""
    run_node(SerialWindNode, args)


if __name__ == '__main__':
    main()
