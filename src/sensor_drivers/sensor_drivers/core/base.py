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

Plausibility (every reject counted by reason in ``counters``, which the node reports):

- encoder counts are differenced modulo 2^32 (an i32 counter wraps without a jump); an
  increment larger than ``ENCODER_SPEED_MARGIN`` x ``max_wheel_speed`` over the record's
  interval (at least ``MIN_ENCODER_INTERVAL``) plus ``ENCODER_SLACK_TICKS`` is a jump
  (``encoder_jump``: rejected, the origin re-taken at the new counts, as after a base reboot);
  an interval of 0 or above ``MAX_ENCODER_INTERVAL`` is ``encoder_interval``;
- ``$NAV`` fields must be finite and within :data:`NAV_LIMITS` (``nav_range``);
- commands: :func:`twist_problem` / :func:`reference_problem` name what is wrong with a
  command before it is used (not finite, beyond :data:`COMMAND_LIMITS`); a non-finite twist
  that reaches :meth:`DifferentialDriveBase.speed_frame` anyway becomes a stop.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

from plume_common.guards import finite

from sensor_drivers.core.framing import (FrameDecoder, LineDecoder, encode_frame,
                                         encode_sentence)

BASE_SPEED = 0x60
BASE_ENCODERS = 0x61
_ENCODERS = struct.Struct('<Iii')

ENCODER_SPEED_MARGIN = 2.0
"""An encoder increment may reach this multiple of ``max_wheel_speed`` x interval."""
ENCODER_SLACK_TICKS = 16
"""Ticks allowed on top of the speed bound (quantisation, sampling jitter)."""
MIN_ENCODER_INTERVAL = 0.01
"""s, the speed bound is never computed over less than this (board time is in ms)."""
MAX_ENCODER_INTERVAL = 10.0
"""s, a longer gap between encoder records (or board time going back) re-takes the origin."""

COMMAND_LIMITS = {'speed': 100.0, 'turn_rate': 100.0, 'heading': 1000.0,
                  'depth': (-100.0, 12000.0)}
"""Largest command a controller can mean: m/s, rad/s, |rad|, m (depth, positive down)."""

NAV_LIMITS = {'position': 1.0e7, 'depth': (-100.0, 12000.0), 'yaw_deg': 3600.0,
              'speed': 50.0, 'yaw_rate_deg': 3600.0}
"""Bounds of a plausible ``$NAV`` record: |m|, m, |deg|, |m/s|, |deg/s|."""


def _wrap_i32(value: int) -> int:
    return ((value + 2 ** 31) % 2 ** 32) - 2 ** 31


def twist_problem(v: float, omega: float) -> Optional[str]:
    """Why a (v m/s, omega rad/s) command is unusable, or ``None``."""
    if not finite(v, omega):
        return 'cmd_not_finite'
    if abs(v) > COMMAND_LIMITS['speed'] or abs(omega) > COMMAND_LIMITS['turn_rate']:
        return 'cmd_out_of_range'
    return None


def reference_problem(speed: float, heading: float, depth: float) -> Optional[str]:
    """Why a (speed m/s, heading rad, depth m) reference is unusable, or ``None``."""
    if not finite(speed, heading, depth):
        return 'reference_not_finite'
    low, high = COMMAND_LIMITS['depth']
    if (abs(speed) > COMMAND_LIMITS['speed'] or abs(heading) > COMMAND_LIMITS['heading']
            or not low <= depth <= high):
        return 'reference_out_of_range'
    return None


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
        self.counters: Dict[str, int] = {'payload': 0, 'encoder_jump': 0,
                                         'encoder_interval': 0, 'command_not_finite': 0}

    def max_increment_ticks(self, interval: float) -> float:
        """Largest plausible encoder increment (ticks) over ``interval`` s."""
        return (self.ticks_per_metre * self.max_wheel_speed * ENCODER_SPEED_MARGIN *
                max(interval, MIN_ENCODER_INTERVAL) + ENCODER_SLACK_TICKS)

    def wheel_speeds(self, v: float, omega: float) -> Tuple[float, float]:
        """Return (left, right) wheel speeds (m/s) for body velocities (m/s, rad/s).

        A non-finite command gives (0, 0): a stop, never a NaN-derived speed.
        """
        if not finite(v, omega):
            self.counters['command_not_finite'] += 1
            return 0.0, 0.0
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
                if interval <= 0.0:
                    self.counters['encoder_interval'] += 1   # duplicate: keep the origin
                    continue
                if interval > MAX_ENCODER_INTERVAL:
                    self.counters['encoder_interval'] += 1
                    self.last = (t_ms, left, right)
                    continue
                d_left, d_right = _wrap_i32(left - l0), _wrap_i32(right - r0)
                limit = self.max_increment_ticks(interval)
                if abs(d_left) > limit or abs(d_right) > limit:
                    self.counters['encoder_jump'] += 1
                    self.last = (t_ms, left, right)
                    continue
                out.append(WheelIncrement(d_left / self.ticks_per_metre,
                                          d_right / self.ticks_per_metre, interval,
                                          left, right))
            self.last = (t_ms, left, right)
        return out

    @property
    def bad_frames(self) -> int:
        """Rejected frames: framing, payload and implausible encoder jumps.

        ``encoder_interval`` (a record with no usable interval: the origin is re-taken) is
        counted apart, the frame itself being sound.
        """
        return self.decoder.bad_frames + self.counters['payload'] + self.counters['encoder_jump']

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
        self.counters: Dict[str, int] = {'payload': 0, 'nav_range': 0}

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
            if not _nav_plausible(t_ms, x, y, depth, yaw, u, v, r):
                self.counters['nav_range'] += 1
                continue
            out.append(NavigationState(t_ms, x, y, depth, math.radians(yaw), u, v,
                                       math.radians(r)))
        return out

    @property
    def bad_frames(self) -> int:
        """Rejected lines."""
        return self.decoder.bad_frames + self.counters['payload'] + self.counters['nav_range']

    def reset_stream(self) -> None:
        """Drop partial input (after a reconnect)."""
        self.decoder.reset_stream()


def _nav_plausible(t_ms: int, x: float, y: float, depth: float, yaw: float, u: float, v: float,
                   r: float) -> bool:
    low, high = NAV_LIMITS['depth']
    return (0 <= t_ms < 2 ** 32 and abs(x) <= NAV_LIMITS['position']
            and abs(y) <= NAV_LIMITS['position'] and low <= depth <= high
            and abs(yaw) <= NAV_LIMITS['yaw_deg'] and abs(u) <= NAV_LIMITS['speed']
            and abs(v) <= NAV_LIMITS['speed'] and abs(r) <= NAV_LIMITS['yaw_rate_deg'])
