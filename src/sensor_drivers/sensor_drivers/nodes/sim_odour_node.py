"""Simulated MiCS-5521 VOC board: plume concentration -> first-order sensor -> baseline.

Subscribes ``ground_truth/odom``, ``/world/info`` and ``/world/filaments``
(plume_msgs/FilamentArray); the concentration at the sensor is (7.17) evaluated on the latest
filament snapshot with ``plume_sim.core.plume.concentration_from_filaments``. Publishes
``odour`` (plume_msgs/OdourReading, sensor-data QoS) at ``rate`` Hz with raw, baseline and
subtracted values (5.3.2).
"""

from __future__ import annotations

from typing import Any, List, Optional, Tuple
import numpy as np
from plume_msgs.msg import FilamentArray, OdourReading

from sensor_drivers.core.sim_models import BaselineSubtractor, OdourSensorModel
from sensor_drivers.nodes.common import run_node, SENSOR_QOS, SNAPSHOT_QOS
from sensor_drivers.nodes.sim_base import SimDriverNode


def filament_arrays(msg: FilamentArray) -> Tuple[np.ndarray, np.ndarray]:
    """Return ``(positions (M, 3), widths (M,))`` of a snapshot (m)."""
    return (np.column_stack([msg.x, msg.y, msg.z]).astype(float),
            np.asarray(msg.width, dtype=float))


def filament_concentration(msg: FilamentArray, point: np.ndarray,
                           arrays: Optional[Tuple[np.ndarray, np.ndarray]] = None,
                           cutoff_widths: float = 3.0) -> float:
    """Concentration (7.17) of a filament snapshot at ``point`` (m, map frame).

    Filaments farther than ``cutoff_widths + 0.5`` widths are dropped before calling
    ``plume_sim.core.plume.concentration_from_filaments`` (which itself cuts at
    ``cutoff_widths``), so the value is the world's own, at a fraction of the cost.
    """
    if len(msg.x) == 0:
        return 0.0
    positions, widths = arrays if arrays is not None else filament_arrays(msg)
    d2 = np.sum((positions - np.asarray(point, dtype=float)[None, :3]) ** 2, axis=1)
    near = d2 < ((cutoff_widths + 0.5) * widths) ** 2
    if not np.any(near):
        return 0.0
    try:
        from plume_sim.core.plume import concentration_from_filaments
    except ImportError:  # pragma: no cover - plume_sim is a sibling package
        w = widths[near]
        inside = d2[near] < (cutoff_widths * w) ** 2
        return float(msg.concentration_scale * msg.molecules_per_filament *
                     np.sum(np.where(inside, np.exp(-d2[near] / w ** 2) / w ** 3, 0.0)))
    return float(concentration_from_filaments(
        positions[near], widths[near], np.asarray(point, dtype=float)[None, :3],
        msg.molecules_per_filament, msg.concentration_scale, cutoff_widths)[0])


class SimOdourNode(SimDriverNode):
    """Simulated odour sensor.

    Parameters: ``rise_90`` (s), ``decay_10`` (s), ``baseline`` (sensor units),
    ``noise`` (sensor units), ``gain``, ``baseline_window`` (s), ``sensor_height`` (m above the
    base frame origin), ``rate`` (Hz, default 20).
    """

    default_rate = 20.0

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('odour_driver', **kwargs)
        self.declare_parameter('rise_90', 0.13)
        self.declare_parameter('decay_10', 0.41)
        self.declare_parameter('baseline', 0.0)
        self.declare_parameter('noise', 0.0)
        self.declare_parameter('gain', 1.0)
        self.declare_parameter('baseline_window', 0.0)
        self.declare_parameter('sensor_height', 0.0)
        self.model = None
        window = float(self.get_parameter('baseline_window').value)
        if not window >= 0.0:
            raise ValueError(f'odour_driver: parameter baseline_window must be >= 0 s, got '
                             f'{window}')
        self.baseline = BaselineSubtractor(window)
        self.snapshot = None
        self.arrays = None
        self.publisher = self.create_publisher(OdourReading, 'odour', SENSOR_QOS)
        self.validate()
        self.create_subscription(FilamentArray, '/world/filaments', self._on_filaments,
                                 SNAPSHOT_QOS)

    def make_model(self, rng: np.random.Generator) -> OdourSensorModel:
        """The first-order sensor model from the declared parameters."""
        value = {n: float(self.get_parameter(n).value)
                 for n in ('rise_90', 'decay_10', 'baseline', 'noise', 'gain')}
        return OdourSensorModel(rng, dt=1.0 / self.sample_rate, **value)

    def _on_filaments(self, msg: FilamentArray) -> None:
        self.snapshot = msg
        self.arrays = filament_arrays(msg)

    def sample(self, t: float) -> None:
        """Publish one odour reading."""
        point = np.array(self.pose[:3], dtype=float)
        point[2] += float(self.get_parameter('sensor_height').value)
        c_true = filament_concentration(self.snapshot, point, self.arrays) \
            if self.snapshot else 0.0
        raw = self.model.update(c_true, t)
        value, raw_air, ready = self.baseline.update(raw, t)
        msg = OdourReading()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = f'{self.robot_id}/base_link'
        msg.robot_id = self.robot_id
        msg.technology = OdourReading.TECHNOLOGY_SIMULATED
        msg.mpn = 'MiCS-5521 (simulated)'
        msg.raw_units = 'concentration'
        msg.raw, msg.raw_air, msg.value, msg.baseline_ready = raw, raw_air, value, ready
        msg.pump_state = 255
        self.publisher.publish(msg)
        self.published()


def main(args: Optional[List[str]] = None) -> None:
    """Run the simulated odour driver."""
    run_node(SimOdourNode, args)


if __name__ == '__main__':
    main()
