"""Robot base driver interface: Khepera differential drive and MEDUSA inner loops.

In simulation the world plays the base (it integrates ``cmd_vel`` / ``reference`` and
publishes ``wheel_encoders`` / ``navigation/odom``); on hardware ``serial_base_node`` does, over
one of these documented protocols (PROTOCOLS.md):

Khepera (binary frames of :mod:`sensor_drivers.core.framing`):

- host -> base ``BASE_SPEED`` (0x60): ``left_mm_s:i16, right_mm_s:i16`` wheel speeds;
- base -> host ``BASE_ENCODERS`` (0x61): ``t_ms:u32, left_ticks:i32, right_ticks:i32``
  absolute encoder counts, at the base's rate. The host differences consecutive counts into
  the wheel increments ``delta_l, delta_r`` (m) of the wind filter's odometry input (17.1).

MEDUSA (checksummed lines of :mod:`sensor_drivers.core.framing`):

- host -> vehicle ``$REF,<speed m/s>,<heading deg CCW from x>,<depth m>*hh``: speed and
  heading references for the vehicle's own inner loops (24.12-24.13, 11.15, 11.20);
- vehicle -> host ``$NAV,<t_ms>,<x m>,<y m>,<depth m>,<yaw deg>,<u m/s>,<v m/s>,<r deg/s>*hh``:
  navigation state in the map frame.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

from sensor_drivers.core.framing import (FrameDecoder, LineDecoder, encode_frame,
                                         encode_sentence)

BASE_SPEED = 0x60
BASE_ENCODERS = 0x61
_ENCODERS = struct.Struct('<Iii')


@dataclass(frozen=True)
class WheelIncrement:
    """Wheel travel since the previous encoder record (m, m) over ``interval`` (s)."""

    left: float
    right: float
    interval: float
    left_ticks: int
    right_ticks: int


class DifferentialDriveBase:
    """Khepera base: (v, omega) -> wheel speeds, encoder counts -> wheel increments.

    Parameters
    ----------
    axle_length : float
        m, distance between the wheels (l of 17.1; Khepera III 0.0841 m).
    ticks_per_metre : float
        Encoder counts per metre of wheel travel.
    max_wheel_speed : float
        m/s, wheel speed saturation (both wheels scaled together, keeping the curvature).
    """

    def __init__(self, axle_length: float = 0.0841, ticks_per_metre: float = 147816.0,
                 max_wheel_speed: float = 0.3) -> None:
        if axle_length <= 0 or ticks_per_metre <= 0 or max_wheel_speed <= 0:
            raise ValueError('axle_length, ticks_per_metre and max_wheel_speed must be > 0')
        self.axle_length = float(axle_length)
        self.ticks_per_metre = float(ticks_per_metre)
        self.max_wheel_speed = float(max_wheel_speed)
        self.decoder = FrameDecoder()
        self.last: Optional[Tuple[int, int, int]] = None
        self.counters: Dict[str, int] = {'payload': 0}

    def wheel_speeds(self, v: float, omega: float) -> Tuple[float, float]:
        """Return (left, right) wheel speeds (m/s) for body velocities (m/s, rad/s)."""
        left = v - omega * self.axle_length / 2.0
        right = v + omega * self.axle_length / 2.0
        peak = max(abs(left), abs(right))
        if peak > self.max_wheel_speed:
            left, right = left * self.max_wheel_speed / peak, right * self.max_wheel_speed / peak
        return left, right

    def speed_frame(self, seq: int, v: float, omega: float) -> bytes:
        """BASE_SPEED frame for a twist."""
        left, right = self.wheel_speeds(v, omega)
        clamp = lambda x: int(max(-32768, min(32767, round(x * 1000.0))))  # noqa: E731
        return encode_frame(BASE_SPEED, seq % 256, struct.pack('<hh', clamp(left), clamp(right)))

    def feed(self, data: bytes) -> List[WheelIncrement]:
        """Consume base output; return wheel increments (first record only sets the origin)."""
        out = []
        for frame in self.decoder.feed(data):
            if frame.type != BASE_ENCODERS or len(frame.payload) != _ENCODERS.size:
                self.counters['payload'] += 1
                continue
            t_ms, left, right = _ENCODERS.unpack(frame.payload)
            if self.last is not None:
                t0, l0, r0 = self.last
                interval = ((t_ms - t0) % 2 ** 32) / 1000.0
                out.append(WheelIncrement((left - l0) / self.ticks_per_metre,
                                          (right - r0) / self.ticks_per_metre, interval,
                                          left, right))
            self.last = (t_ms, left, right)
        return out

    @property
    def bad_frames(self) -> int:
        """Rejected frames."""
        return self.decoder.bad_frames + self.counters['payload']

    def reset_stream(self) -> None:
        """Drop partial input and re-take the encoder origin after a reconnect.

        The base may have rebooted and restarted its counts.
        """
        self.decoder.reset_stream()
        self.last = None

    def heading_change(self, increment: WheelIncrement) -> float:
        """(17.1) odometry rotation (delta_r - delta_l) / l of one increment (rad)."""
        return (increment.right - increment.left) / self.axle_length


@dataclass(frozen=True)
class NavigationState:
    """MEDUSA navigation state: m, m, m (depth, positive down), rad, m/s, m/s, rad/s."""

    t_ms: int
    x: float
    y: float
    depth: float
    yaw: float
    u: float
    v: float
    r: float


class MedusaBase:
    """MEDUSA: references out, navigation state back, over checksummed lines."""

    def __init__(self) -> None:
        self.decoder = LineDecoder()
        self.counters: Dict[str, int] = {'payload': 0}

    @staticmethod
    def reference_line(speed: float, heading: float, depth: float) -> bytes:
        """``$REF`` line for a speed (m/s), heading (rad, map frame) and depth (m) reference."""
        for name, value in (('speed', speed), ('heading', heading), ('depth', depth)):
            if not math.isfinite(value):
                raise ValueError(f'reference.{name} is not finite: {value}')
        return encode_sentence('REF', [f'{max(speed, 0.0):.3f}',
                                       f'{math.degrees(heading):.2f}', f'{depth:.2f}'])

    def feed(self, data: bytes) -> List[NavigationState]:
        """Consume vehicle output; return navigation states."""
        out = []
        for name, fields in self.decoder.feed(data):
            if name != 'NAV' or len(fields) != 8:
                self.counters['payload'] += 1
                continue
            try:
                t_ms = int(fields[0])
                x, y, depth, yaw, u, v, r = (float(f) for f in fields[1:])
            except ValueError:
                self.counters['payload'] += 1
                continue
            if not all(math.isfinite(q) for q in (x, y, depth, yaw, u, v, r)):
                self.counters['payload'] += 1
                continue
            out.append(NavigationState(t_ms, x, y, depth, math.radians(yaw), u, v,
                                       math.radians(r)))
        return out

    @property
    def bad_frames(self) -> int:
        """Rejected lines."""
        return self.decoder.bad_frames + self.counters['payload']

    def reset_stream(self) -> None:
        """Drop partial input (after a reconnect)."""
        self.decoder.reset_stream()
