"""Throughput of the drivers' hot paths (wall-clock timings live here, not in the tests).

``python -m sensor_drivers.bench`` prints, on this machine: binary frames decoded per second
(COBS + CRC-16 + record), NMEA lines per second, wind log-likelihood estimates per second, IR
blocks converted per second, and the cost of one simulated odour sample over a filament
snapshot of the wind-tunnel size (4000 filaments).
"""

from __future__ import annotations

import argparse
import math
import time
from typing import List, Optional

import numpy as np
from plume_sim.core.plume import concentration_from_filaments

from sensor_drivers.core.framing import encode_sentence
from sensor_drivers.core.ir_board import IrBoardModel
from sensor_drivers.core.parsers import DeviceParser
from sensor_drivers.core.records import WindRaw, record_frame
from sensor_drivers.core.sim_models import wrap_angle
from sensor_drivers.core.wind_estimator import (ThermistorRingModel, WindCalibrationRecorder,
                                                WindDirectionEstimator)


def _rate(count: int, seconds: float) -> str:
    return f'{count / seconds:12.0f} /s'


def main(argv: Optional[List[str]] = None) -> None:
    """Run the benchmarks and print one line each."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('-n', type=int, default=20000, help='items per benchmark')
    n = parser.parse_args(argv).n
    rng = np.random.default_rng(1)

    stream = b''.join(record_frame(WindRaw(k, k % 65536, (31000,) * 6), k) for k in range(n))
    start = time.perf_counter()
    records = DeviceParser('wind', 'binary').feed(stream)
    print(f'binary frames (WIND_RAW)      {_rate(len(records), time.perf_counter() - start)}')

    lines = encode_sentence('NTC', [12, 31012, 30877, 30550, 30901, 31200, 31044]) * n
    start = time.perf_counter()
    records = DeviceParser('wind', 'nmea').feed(lines)
    print(f'NMEA lines ($NTC)             {_rate(len(records), time.perf_counter() - start)}')

    ring = ThermistorRingModel(rng)
    recorder = WindCalibrationRecorder(samples_per_direction=10, settle_s=0.0)
    heading, t = 0.0, 0.0
    while not recorder.done:
        heading += recorder.step(t, heading, ring.raw(wrap_angle(math.pi - heading), 1.0)) * 0.05
        t += 0.05
    estimator = WindDirectionEstimator(recorder.result())
    samples = [ring.raw(float(a), 1.0) for a in rng.uniform(-math.pi, math.pi, n // 10)]
    start = time.perf_counter()
    for raw in samples:
        estimator.estimate(raw)
    print(f'wind estimates (64 x 6)       {_rate(len(samples), time.perf_counter() - start)}')

    board = IrBoardModel()
    blocks = [board.synthesise(1.0, float(b)) for b in rng.uniform(-math.pi, math.pi, n // 10)]
    start = time.perf_counter()
    for rssi in blocks:
        board.estimate(rssi)
    print(f'IR blocks -> range/bearing    {_rate(len(blocks), time.perf_counter() - start)}')

    positions = np.column_stack([rng.uniform(0, 14, 4000), rng.uniform(0, 3.5, 4000),
                                 rng.uniform(0, 0.3, 4000)])
    widths = np.full(4000, 0.1)
    point = np.array([[7.0, 1.7, 0.0]])
    reps = 200
    start = time.perf_counter()
    for _ in range(reps):
        concentration_from_filaments(positions, widths, point, 8.3e9, 1e-10)
    per_call = (time.perf_counter() - start) / reps
    print(f'odour sample, 4000 filaments  {per_call * 1e3:12.3f} ms')


if __name__ == '__main__':
    main()
