"""ROS 2 node of a single-robot baseline plume tracer (surge-cast, casting or upwind).

Thin adapter around :class:`formation_control.core.baselines.BaselineCore` (all behaviour is
there; the headless runner steps the same core). Per robot (under its namespace, relative
names):

Subscribes
    ``wind`` (WindReading: ``direction``, the flow comes from, robot frame), ``odour``
    (OdourReading: ``value``, once the baseline is ready), ``wheel_encoders``
    (WheelEncoders: increments for dead reckoning); sensor streams, best effort.
Publishes
    ``cmd_vel`` (TwistStamped, reliable, stamped with the control time every tick: the
    world's lockstep paces on it) and ``tracer/status`` (TracerStatus, reliable, same stamp):
    the launcher's monitor reads it as it reads a tracer's. ``mode`` is the behaviour mapped by
    :data:`formation_control.core.baselines.STATUS_MODES` (wait -> parked, search and cast ->
    finding, surge / upwind / in plume -> tracing); the formation-only fields are NaN.

Declared parameters
    every :class:`~formation_control.core.baselines.BaselineParams` field, typed, plus
    :data:`~formation_control.core.baselines.NODE_PARAMETERS` (``method``,
    ``control_period``, ``axle_length``, ``seed``, ``robot_id``). Gains can be changed at run
    time (validated); the others need a restart.
Diagnostics
    ``/diagnostics`` status ``<robot>/baseline``: inputs accepted and rejected by reason
    (the core checks every reading, the node the stamps); every callback is guarded (an
    exception is logged and counted, never raised into the executor).
"""

from __future__ import annotations

import dataclasses
from typing import List, Optional

from geometry_msgs.msg import TwistStamped
from plume_msgs.msg import OdourReading, TracerStatus, WheelEncoders, WindReading
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node

from formation_control.core.baselines import (baseline_from_parameters, BaselineParams,
                                              NODE_PARAMETERS, params_from_mapping)
from formation_control.core.checks import message_stamp_problem
from formation_control.messages import status_to_msg
from plume_common.diagnostics import Diagnostics, guarded, reject_task
from plume_common.node_main import run_node
from plume_common.qos import RELIABLE_QOS, SENSOR_QOS
from plume_common.stamps import seconds

#: parameters that select the behaviour or size the loop: changing them needs a restart
STRUCTURAL = set(NODE_PARAMETERS)


class BaselineNode(Node):
    """One robot's baseline plume tracer (node name ``baseline``)."""

    def __init__(self, **kwargs) -> None:
        super().__init__('baseline', **kwargs)
        gains = [f.name for f in dataclasses.fields(BaselineParams)]
        for field in dataclasses.fields(BaselineParams):
            self.declare_parameter(field.name, field.default, ParameterDescriptor(
                description=f'BaselineParams.{field.name} (see formation_control README)'))
        for name, (value, description) in NODE_PARAMETERS.items():
            self.declare_parameter(name, value, ParameterDescriptor(description=description))
        values = {name: self.get_parameter(name).value for name in gains + list(NODE_PARAMETERS)}
        namespace_id = self.get_namespace().strip('/').split('/')[-1]
        self.core, period = baseline_from_parameters(
            values, where=self.get_fully_qualified_name(), robot_id=namespace_id)
        if not self.core.robot_id:
            raise ValueError('robot_id: empty and the node has no namespace to take it from')
        self.robot_id = self.core.robot_id
        self.rejects = rejects = self.core.rejects
        self.create_subscription(WindReading, 'wind',
                                 guarded(self, rejects, self._on_wind, 'on_wind'), SENSOR_QOS)
        self.create_subscription(OdourReading, 'odour',
                                 guarded(self, rejects, self._on_odour, 'on_odour'), SENSOR_QOS)
        self.create_subscription(WheelEncoders, 'wheel_encoders',
                                 guarded(self, rejects, self._on_wheels, 'on_wheels'), SENSOR_QOS)
        self.cmd_pub = self.create_publisher(TwistStamped, 'cmd_vel', RELIABLE_QOS)
        self.status_pub = self.create_publisher(TracerStatus, 'tracer/status', RELIABLE_QOS)
        self.add_on_set_parameters_callback(self._on_parameters)
        self.timer = self.create_timer(period, guarded(self, rejects, self._on_timer, 'timer'))
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/baseline', self.robot_id)
        self.diagnostics.add(reject_task(rejects))
        self.get_logger().info(f'baseline {self.robot_id}: {self.core.method}, '
                               f'control period {period} s')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _fresh(self, msg) -> Optional[float]:
        """Return the reception time if the stamp is usable (0 = unstamped), else count."""
        now = self._now()
        problem = message_stamp_problem(seconds(msg.header.stamp), now)
        if problem:
            self.rejects.reject(problem)
            return None
        return now

    # ---------------------------------------------------------------- callbacks
    def _on_wind(self, msg: WindReading) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.core.add_wind(msg.direction, t)

    def _on_odour(self, msg: OdourReading) -> None:
        t = self._fresh(msg)
        if t is not None and (msg.baseline_ready
                              or msg.technology == OdourReading.TECHNOLOGY_SIMULATED):
            self.core.add_odour(msg.value, t)

    def _on_wheels(self, msg: WheelEncoders) -> None:
        t = self._fresh(msg)
        if t is not None:
            self.core.add_odometry(msg.left_increment, msg.right_increment, t)

    def _on_parameters(self, parameters: List) -> SetParametersResult:
        changed = {}
        for p in parameters:
            if p.name == 'use_sim_time':
                continue
            if p.name in STRUCTURAL:
                return SetParametersResult(successful=False,
                                           reason=f'{p.name}: needs a node restart')
            changed[p.name] = p.value
        if not changed:
            return SetParametersResult(successful=True)
        values = dataclasses.asdict(self.core.params)
        values.update(changed)
        try:
            params, _extras = params_from_mapping(values, where='parameters')
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.core.set_params(params)
        return SetParametersResult(successful=True)

    def _on_timer(self) -> None:
        now = self.get_clock().now()
        out = self.core.step(now.nanoseconds * 1e-9)
        stamp = now.to_msg()
        twist = TwistStamped()
        twist.header.stamp = stamp
        twist.header.frame_id = f'{self.robot_id}/base_link'
        twist.twist.linear.x = out.linear_velocity
        twist.twist.angular.z = out.angular_velocity
        self.cmd_pub.publish(twist)
        self.status_pub.publish(status_to_msg(out.status, stamp, f'{self.robot_id}/base_link'))


def main(args: Optional[List[str]] = None) -> None:
    """Run the baseline node (standard Jazzy main)."""
    run_node(BaselineNode, args)


if __name__ == '__main__':
    main()
