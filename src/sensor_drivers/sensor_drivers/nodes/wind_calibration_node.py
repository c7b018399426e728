"""Wind board calibration command: turn through 64 headings in steady wind, record, save.

Run it next to ``serial_wind_node`` (which publishes the raw thermistors in
``WindReading.thermistor_raw``) with the robot in a uniform flow, looking downwind
(``initial_direction`` = pi, as the toolbox procedure). Subscribes ``wind`` and
``wheel_encoders`` (heading change (17.1): (delta_r - delta_l) / l), publishes ``cmd_vel``
(TwistStamped); when all headings are recorded writes ``output_file`` (format in
``sensor_drivers.core.wind_estimator``), stops the robot and exits (``main`` spins until
``finished``).
"""

from __future__ import annotations

from typing import Any, List, Optional
import rclpy
from geometry_msgs.msg import TwistStamped
from plume_msgs.msg import WheelEncoders, WindReading
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from sensor_drivers.core.parameters import WIND_CALIBRATION_PARAMETERS
from sensor_drivers.core.wind_estimator import WindCalibrationRecorder
from sensor_drivers.nodes.common import RELIABLE_QOS, SENSOR_QOS


class WindCalibrationNode(Node):
    """Calibration procedure node.

    Parameters: ``output_file`` (path), ``directions`` (64), ``samples_per_direction``,
    ``settle_s`` (s), ``turn_rate`` (rad/s), ``initial_direction`` (rad), ``normalise``,
    ``axle_length`` (m), ``control_period`` (s).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('wind_calibration', **kwargs)
        for name, default in WIND_CALIBRATION_PARAMETERS.items():
            self.declare_parameter(name, default)
        self.recorder = WindCalibrationRecorder(
            int(self.get_parameter('directions').value),
            int(self.get_parameter('samples_per_direction').value),
            float(self.get_parameter('settle_s').value),
            float(self.get_parameter('turn_rate').value),
            float(self.get_parameter('initial_direction').value),
            int(self.get_parameter('normalise').value))
        self.axle = float(self.get_parameter('axle_length').value)
        self.heading_change = 0.0
        self.raw = None
        self.finished = False
        self.cmd = self.create_publisher(TwistStamped, 'cmd_vel', RELIABLE_QOS)
        self.create_subscription(WindReading, 'wind', self._on_wind, SENSOR_QOS)
        self.create_subscription(WheelEncoders, 'wheel_encoders', self._on_encoders,
                                 SENSOR_QOS)
        self.create_timer(float(self.get_parameter('control_period').value), self._step)

    def _on_wind(self, msg: WindReading) -> None:
        if len(msg.thermistor_raw):
            self.raw = list(msg.thermistor_raw)

    def _on_encoders(self, msg: WheelEncoders) -> None:
        # (17.1) rotation from the wheel increments
        self.heading_change += (msg.right_increment - msg.left_increment) / self.axle

    def _step(self) -> None:
        if self.finished:
            return
        now = self.get_clock().now()
        omega = self.recorder.step(now.nanoseconds * 1e-9, self.heading_change, self.raw)
        self.raw = None
        twist = TwistStamped()
        twist.header.stamp = now.to_msg()
        twist.twist.angular.z = float(omega)
        self.cmd.publish(twist)
        if self.recorder.done:
            path = self.get_parameter('output_file').value
            self.recorder.result().save(path)
            self.get_logger().info(f'wind calibration written to {path}')
            stop = TwistStamped()
            stop.header.stamp = now.to_msg()
            self.cmd.publish(stop)
            self.finished = True


def main(args: Optional[List[str]] = None) -> None:
    """Run the calibration until it has written its file (or is interrupted)."""
    rclpy.init(args=args)
    node = WindCalibrationNode()
    try:
        while rclpy.ok() and not node.finished:
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():  # a take/publish racing the SIGINT shutdown is part of it
            raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
