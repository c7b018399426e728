"""MiCS-5521 VOC board over a serial bridge: raw VOC and pump state, start-up baseline.

Reads ODOR_VOC records (binary frames, or ``$VOC`` lines) from ``port``; publishes ``odour``
(plume_msgs/OdourReading, sensor data) with raw counts of channel ``sensor_index``, the
baseline averaged over the first ``baseline_window`` s (three minutes in the thesis trials,
5.3.2) and the subtracted value; ``/diagnostics``. On every (re)connection the driver starts the
stream and sets the pump speed (binary protocol).
"""

from __future__ import annotations

from typing import Any, List, Optional
from plume_msgs.msg import OdourReading

from sensor_drivers.core.parsers import DeviceParser
from sensor_drivers.core.records import pump_command, pump_state_byte, stream_command
from sensor_drivers.core.sim_models import BaselineSubtractor
from sensor_drivers.nodes.common import run_node, sec_to_stamp, SENSOR_QOS, SerialDriverNode


class SerialOdourNode(SerialDriverNode):
    """Serial odour driver.

    Parameters: ``protocol`` (binary/nmea), ``sensor_index`` (0..2), ``baseline_window`` (s),
    ``invert`` (bool: value = raw_air - raw), ``pump_id`` (0..2), ``pump_speed`` (0 fastest ..
    4096 off), ``sample_interval_ms``, ``counts_per_unit`` (raw, baseline and value are
    published in counts / counts_per_unit).
    """

    sensor_key = 'odour'

    i2c_device = 'odour'

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('odour_driver', **kwargs)

    def configure(self) -> None:
        """Read the odour parameters (declared from SERIAL_DEVICE_PARAMETERS)."""
        self.counts_per_unit = float(self.get_parameter('counts_per_unit').value)
        if not self.counts_per_unit > 0:
            raise ValueError('odour_driver: parameter counts_per_unit must be > 0, got '
                             f'{self.counts_per_unit}')
        self.protocol = self.get_parameter('protocol').value
        self.sensor_index = int(self.get_parameter('sensor_index').value)
        if self.sensor_index not in (0, 1, 2):
            raise ValueError(f'odour_driver: parameter sensor_index must be 0, 1 or 2, got '
                             f'{self.sensor_index}')
        window = float(self.get_parameter('baseline_window').value)
        if not window >= 0.0:
            raise ValueError(f'odour_driver: parameter baseline_window must be >= 0 s, got '
                             f'{window}')
        self.baseline = BaselineSubtractor(window)
        self.invert = bool(self.get_parameter('invert').value)
        self.interval_ms = int(self.get_parameter('sample_interval_ms').value)
        self.pump = (int(self.get_parameter('pump_id').value),
                     int(self.get_parameter('pump_speed').value))
        pump_command(0, *self.pump)  # validates pump_id / pump_speed
        stream_command(0, True, self.interval_ms)
        self._parser = DeviceParser('odour', self.protocol)
        self.publisher = self.create_publisher(OdourReading, 'odour', SENSOR_QOS)

    def on_connect(self) -> bytes:
        """Start the stream and set the pump (binary protocol)."""
        if self.protocol != 'binary':
            return b''
        return stream_command(0, True, self.interval_ms) + pump_command(1, *self.pump)

    def on_bytes(self, data: bytes, t: float) -> None:
        """Decode VOC records and publish readings, stamped at receipt ``t``."""
        for record in self.parser.feed(data):
            raw = float(record.voc[self.sensor_index]) / self.counts_per_unit
            if self.invert:
                value, raw_air, ready = self.baseline.update(-raw, t)
                raw_air = -raw_air
            else:
                value, raw_air, ready = self.baseline.update(raw, t)
            msg = OdourReading()
            msg.header.stamp = sec_to_stamp(t)
            msg.header.frame_id = f'{self.robot_id}/base_link'
            msg.robot_id = self.robot_id
            msg.technology = OdourReading.TECHNOLOGY_MOX
            msg.manufacturer, msg.mpn = 'SGX Sensortech (e2v)', 'MiCS-5521'
            msg.raw_units = 'adc_counts' if self.counts_per_unit == 1.0 else \
                f'adc_counts/{self.counts_per_unit:g}'
            msg.raw, msg.raw_air, msg.value, msg.baseline_ready = raw, raw_air, value, ready
            msg.pump_state = pump_state_byte(min(record.pump))
            self.publisher.publish(msg)
            self.record_received(t)


def main(args: Optional[List[str]] = None) -> None:
    """Run the driver."""
    run_node(SerialOdourNode, args)


if __name__ == '__main__':
    main()
