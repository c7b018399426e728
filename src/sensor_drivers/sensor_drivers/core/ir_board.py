"""IR relative range-and-bearing board: eight sector strengths -> range and bearing.

The public host model of the Khepera III Toolbox (docs/sources.md#ir-board), implemented as is:

1. reject the block if any RSSI is 0 or |RSSI| > 17000 (corrupt I2C data);
2. pick the sector s maximising ``r[s-1] + r[s] + r[s+1]`` (indices mod 8);
3. with the sector's scalings ``sl, sc, sr``:
   ``b = (sl r[s-1] + 2 sc r[s] + sr r[s+1]) / (2 cos45 + 2)``,
   ``c = (sl r[s-1] - sr r[s+1]) / (2 sin45)``;
4. ``bearing = atan2(c, b) - s 2 pi / 8`` wrapped to (-pi, pi]; ``rho = sqrt(b^2 + c^2)``;
5. ``range = alpha exp(-(rho/beta)^gamma) + u - rho / v`` (m).

Calibration file: the toolbox's own format (``/etc/khepera/relativepositionboard``), one
line per ``robot_id sector scaling_left scaling_center scaling_right alpha beta gamma u v``;
``robot_id 0`` supplies defaults for all sectors of every robot; lines of the own robot id
override per sector. ``#`` starts a comment (our addition).

The board calibration "works on the receiving side only" (5.3.3): emitter power differences
remain, which is what the pairwise mean ranges of 17.2.1 compensate.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from sensor_drivers.core.records import RSSI_LIMIT
from sensor_drivers.core.sim_models import wrap_angle

SECTORS = 8
COS45 = math.cos(math.pi / 4)
SIN45 = math.sin(math.pi / 4)


class IrCalibrationError(ValueError):
    """Invalid IR calibration file; the message names the line and field."""


@dataclass(frozen=True)
class SectorCalibration:
    """Model parameters of one receiver sector (toolbox defaults)."""

    scaling_left: float = 2.18
    scaling_center: float = 1.0
    scaling_right: float = 2.08
    alpha: float = 2.66
    beta: float = 2105.36
    gamma: float = 2.58
    u: float = 0.62
    v: float = 21887.61

    def range_of(self, rho: float) -> float:
        """Range (m) for a combined strength ``rho`` (board units), step 5."""
        return self.alpha * math.exp(-(rho / self.beta) ** self.gamma) + self.u - rho / self.v

    def rho_of(self, range_m: float) -> float:
        """Invert :meth:`range_of` by bisection (monotone decreasing in rho)."""
        low, high = 0.0, 60000.0
        if range_m >= self.range_of(low):
            return low
        if range_m <= self.range_of(high):
            return high
        for _ in range(80):
            middle = 0.5 * (low + high)
            if self.range_of(middle) > range_m:
                low = middle
            else:
                high = middle
        return 0.5 * (low + high)


FIELDS = ('robot_id', 'sector', 'scaling_left', 'scaling_center', 'scaling_right', 'alpha',
          'beta', 'gamma', 'u', 'v')


class IrBoardModel:
    """Range and bearing from one stream block, with per-sector calibration.

    Parameters
    ----------
    sectors : sequence of SectorCalibration, optional
        Eight sector calibrations (toolbox defaults if omitted).
    """

    def __init__(self, sectors: Optional[Sequence[SectorCalibration]] = None) -> None:
        self.sectors: List[SectorCalibration] = list(sectors or [SectorCalibration()] * SECTORS)
        if len(self.sectors) != SECTORS:
            raise IrCalibrationError(f'sectors: need {SECTORS}, got {len(self.sectors)}')
        self.rejected = 0

    @classmethod
    def from_file(cls, path: Union[str, pathlib.Path], robot_id: int) -> 'IrBoardModel':
        """Load the calibration of ``robot_id`` from a toolbox-format file."""
        path = pathlib.Path(path)
        try:
            text = path.read_text(encoding='utf-8')
        except OSError as error:
            raise IrCalibrationError(f'calibration_file: cannot read {path}: {error}') from None
        defaults: Dict[int, SectorCalibration] = {}
        own: Dict[int, SectorCalibration] = {}
        for number, raw_line in enumerate(text.splitlines(), start=1):
            line = raw_line.split('#', 1)[0].strip()
            if not line:
                continue
            parts = line.split()
            where = f'{path}:{number}'
            if len(parts) != len(FIELDS):
                raise IrCalibrationError(f'{where}: {len(parts)} fields, expected '
                                         f'{len(FIELDS)} ({" ".join(FIELDS)})')
            try:
                rid, sector = int(parts[0]), int(parts[1])
                values = [float(p) for p in parts[2:]]
            except ValueError:
                raise IrCalibrationError(f'{where}: non-numeric field') from None
            if not 0 <= sector < SECTORS:
                raise IrCalibrationError(f'{where}: field sector {sector} outside 0..7')
            for name, value in zip(FIELDS[2:], values):
                if not math.isfinite(value) or (name in ('beta', 'v', 'gamma') and value <= 0):
                    raise IrCalibrationError(f'{where}: field {name} = {value} invalid')
            entry = SectorCalibration(*values)
            if rid == 0:
                defaults[sector] = entry
            elif rid == robot_id:
                own[sector] = entry
        sectors = [own.get(s, defaults.get(s, SectorCalibration())) for s in range(SECTORS)]
        return cls(sectors)

    def estimate(self, rssi: Sequence[int]) -> Optional[Tuple[float, float, float]]:
        """Return ``(range m, bearing rad, rho)`` for one block, or None if rejected."""
        r = [float(v) for v in rssi]
        if len(r) != SECTORS or any(v == 0 or abs(v) > RSSI_LIMIT for v in r):
            self.rejected += 1
            return None
        # step 2: strongest sector by the unweighted triple sum (toolbox C code)
        sums = [r[(s - 1) % SECTORS] + r[s] + r[(s + 1) % SECTORS] for s in range(SECTORS)]
        s = int(np.argmax(sums))
        cal = self.sectors[s]
        left, centre, right = r[(s - 1) % SECTORS], r[s], r[(s + 1) % SECTORS]
        # step 3
        b = (cal.scaling_left * left + 2 * cal.scaling_center * centre +
             cal.scaling_right * right) / (2 * COS45 + 2)
        c = (cal.scaling_left * left - cal.scaling_right * right) / (2 * SIN45)
        # step 4
        bearing = wrap_angle(math.atan2(c, b) - s * 2 * math.pi / SECTORS)
        rho = math.hypot(b, c)
        # step 5
        return cal.range_of(rho), bearing, rho

    def synthesise(self, range_m: float, bearing: float, floor: int = 40) -> List[int]:
        """Eight RSSI values that :meth:`estimate` maps back to ``(range_m, bearing)``.

        For emulated boards: the sector nearest the bearing gets the two-equation solution of
        step 3, the other sectors a small ``floor`` strength.
        """
        s = int(round(-bearing / (2 * math.pi / SECTORS))) % SECTORS
        cal = self.sectors[s]
        phi = wrap_angle(bearing + s * 2 * math.pi / SECTORS)
        rho = cal.rho_of(range_m)
        b, c = rho * math.cos(phi), rho * math.sin(phi)
        sides = 0.35 * (2 * COS45 + 2) * b
        left = (sides + SIN45 * c) / cal.scaling_left
        right = (sides - SIN45 * c) / cal.scaling_right
        centre = ((2 * COS45 + 2) * b - 2 * sides) / (2 * cal.scaling_center)
        values = [float(floor)] * SECTORS
        values[(s - 1) % SECTORS], values[s], values[(s + 1) % SECTORS] = left, centre, right
        return [int(round(min(max(v, 1.0), RSSI_LIMIT))) for v in values]
