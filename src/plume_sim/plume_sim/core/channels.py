"""Communication and sensing channels: IR line of sight, the acoustic medium, radio links.

Acoustic timing model (Tritech Micron style; thesis 11.2 and docs/sources.md#acoustic-channel):

* A frame sent at ``t_send`` (first bit leaves) by ``src`` reaches a receiver at distance
  ``r`` with its first bit at ``t_send + r / c + jitter (+ multipath delay)`` and its last bit
  ``duration`` later, where ``duration = frame_duration + 8 * len(payload) / bit_rate``
  (``bit_rate = 0`` leaves out the payload air time). ``receive_stamp`` is the last bit.
* ``jitter`` is Gaussian with ``sqrt(2) * range_noise_std / c`` per leg, so a two-way range
  computed from a round trip has standard deviation ``range_noise_std`` (0.2 m).
* With probability ``outlier_probability`` a frame takes a longer (multipath) path, adding
  ``U(outlier_min, outlier_max) / c``: ranges are overestimated, never underestimated.
* Each reception is lost independently with ``loss_probability``; frames beyond ``max_range``
  are not heard.
* Bursty loss (Gilbert-Elliott, off by default): each path between two modems is a two-state
  continuous-time Markov chain, good or bad; in the bad state every reception on that path
  (either direction) is lost, in the good state only the independent loss applies. The user
  parameters are the long-run fraction of time a path is bad, ``burst_loss_probability`` (the
  mean loss of the bursts alone; with both, the mean reception loss is
  ``b + (1 - b) loss_probability``), and the mean length of a bad period,
  ``burst_mean_duration`` (s). Good and bad periods are exponential with means
  ``burst_mean_duration (1 - b) / b`` and ``burst_mean_duration``; a path starts in its
  stationary distribution. The chains draw from their own generator, derived from the
  medium's seed (not from its stream), so with bursts on or off the noise, outlier and
  independent-loss samples are the same, and with ``burst_loss_probability = 0`` nothing is
  drawn at all. Paths are advanced at each frame's send time, in send order.
* Half duplex: a modem does not hear a frame whose reception overlaps its own transmission.
  Collisions: two receptions that overlap at one modem are both lost.
* Transponder replies (``auto_reply``, the default): when a ``KIND_RANGE_REQUEST`` addressed
  to a modem is received, the medium itself sends that modem's ``KIND_RANGE_REPLY``,
  ``reply_latency`` s after the request's last bit, carrying the payload that modem armed last
  (a ``KIND_RANGE_REPLY`` frame handed to :meth:`AcousticMedium.send` by a modem arms its
  payload and is not transmitted). The two-way range is then
  ``c * (t_reply_rx - t_request_tx - reply_latency - 2 * duration) / 2``, where the times are
  the request's ``send_stamp`` and the reply's ``receive_stamp``.
  With ``auto_reply`` false every frame is transmitted as given.
* Mission events (:mod:`plume_sim.core.events`) may change ``loss_probability``,
  ``outlier_probability`` and ``burst_loss_probability``, add outage windows (receptions
  arriving inside are lost) and mute a modem (a silenced robot: it neither sends, nor
  receives, nor answers requests).
"""

from __future__ import annotations

import heapq
import itertools
import math
import zlib
from dataclasses import dataclass, field, fields
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1
KIND_DATA = 2

PositionLookup = Callable[[str], np.ndarray]


def segment_blocked(a: np.ndarray, b: np.ndarray, centre: np.ndarray, radius: float,
                    height: float) -> bool:
    """Return True when the segment a-b passes through a vertical cylinder.

    Parameters
    ----------
    a, b : ndarray, shape (3,)
        m, segment end points.
    centre : ndarray, shape (3,)
        m, base centre of the cylinder (its z is the bottom).
    radius, height : float
        m, cylinder size.
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    c = np.asarray(centre, float)
    d = b[:2] - a[:2]
    denom = float(d @ d)
    s = 0.0 if denom == 0 else float(np.clip((c[:2] - a[:2]) @ d / denom, 0.0, 1.0))
    closest = a + s * (b - a)
    if np.linalg.norm(closest[:2] - c[:2]) >= radius:
        return False
    return c[2] <= closest[2] <= c[2] + height


#: relative margin (of the coordinates' magnitude) within which
#: :func:`segment_blocked_clear` leaves the decision to :func:`segment_blocked`
_CLEAR_MARGIN = 1e-9


def segment_blocked_clear(ax: float, ay: float, az: float, bx: float, by: float, bz: float,
                          cx: float, cy: float, cz: float, radius: float,
                          height: float) -> Optional[bool]:
    """:func:`segment_blocked` in scalar arithmetic where the answer is clear, else None.

    The same closest point and distance, on floats; the sums may round differently from
    numpy's dot products in the last bits, so a case within ``_CLEAR_MARGIN`` of a decision
    bound (the radius, the cylinder's bottom or top), for either direction of the segment,
    returns None: the caller then runs :func:`segment_blocked` (the answer is always its).
    """
    dx, dy = bx - ax, by - ay
    denom = dx * dx + dy * dy
    scale = max(abs(ax), abs(ay), abs(az), abs(bx), abs(by), abs(bz), abs(cx), abs(cy),
                abs(cz), radius, height, 1.0)
    tol = _CLEAR_MARGIN * scale
    if denom == 0.0:
        if dx != 0.0 or dy != 0.0 or az != bz:
            # an underflow (numpy's sum may differ), or a vertical segment, whose answer in
            # segment_blocked depends on its direction (it tests the start point's height)
            return None
        s = 0.0
    elif denom < 1e-200:
        return None
    else:
        s = min(max(((cx - ax) * dx + (cy - ay) * dy) / denom, 0.0), 1.0)
    px, py, pz = ax + s * dx - cx, ay + s * dy - cy, az + s * (bz - az)
    distance = math.sqrt(px * px + py * py)
    if distance >= radius + tol:
        return False
    if distance > radius - tol:
        return None
    if cz + tol < pz < cz + height - tol:
        return True
    if pz < cz - tol or pz > cz + height + tol:
        return False
    return None


def _probability(name: str, value: float) -> float:
    """Return ``value`` as a float in [0, 1] or raise ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not 0.0 <= float(value) <= 1.0:
        raise ValueError(f'{name} must be in [0, 1], got {value!r}')
    return float(value)


def _window(name: str, start: float, end: float) -> tuple:
    """Return ``(start, end)`` (s) or raise ``ValueError`` unless ``end > start``."""
    start, end = float(start), float(end)
    if not (math.isfinite(start) and end > start):
        raise ValueError(f'{name}: expected start < end, got [{start}, {end})')
    return start, end


@dataclass
class AcousticParams:
    """Acoustic medium parameters (SI units).

    Attributes
    ----------
    sound_speed : float
        m/s (1500).
    frame_duration : float
        s, base duration of one frame (chirp) at a receiver.
    bit_rate : float
        bit/s added air time per payload byte (0 = not modelled; the Micron is 40 bit/s).
    reply_latency : float
        s, transponder turnaround from request reception to reply (about 0.5 s, 11.2).
    range_noise_std : float
        m, standard deviation of a two-way range (0.2 m).
    outlier_probability : float
        probability that a frame takes a longer multipath path.
    outlier_min, outlier_max : float
        m, extra path length of a multipath frame.
    loss_probability : float
        independent probability that a reception is lost.
    burst_loss_probability : float
        bursty loss (Gilbert-Elliott): long-run fraction of time a path is in its bad state,
        where every reception is lost (0 = off).
    burst_mean_duration : float
        s, mean length of a bad period (> 0).
    max_range : float
        m, frames beyond are not heard (Micron: 500 m horizontal).
    auto_reply : bool
        the medium answers addressed ranging requests itself (transponder behaviour).
    """

    sound_speed: float = 1500.0
    frame_duration: float = 0.05
    bit_rate: float = 0.0
    reply_latency: float = 0.5
    range_noise_std: float = 0.2
    outlier_probability: float = 0.05
    outlier_min: float = 2.0
    outlier_max: float = 20.0
    loss_probability: float = 0.02
    burst_loss_probability: float = 0.0
    burst_mean_duration: float = 10.0
    max_range: float = 500.0
    auto_reply: bool = True

    @classmethod
    def from_dict(cls, cfg: dict) -> 'AcousticParams':
        """Build from a config dict; unknown or malformed fields raise ``ValueError``."""
        known = {f.name for f in fields(cls)}
        unknown = set(cfg) - known
        if unknown:
            raise ValueError(f'acoustic: unknown field(s) {sorted(unknown)}; '
                             f'known: {sorted(known)}')
        p = cls(**cfg)
        for f in fields(cls):
            value = getattr(p, f.name)
            if f.name == 'auto_reply':
                if not isinstance(value, bool):
                    raise ValueError(f'acoustic.auto_reply must be true or false, got {value!r}')
                continue
            try:
                setattr(p, f.name, float(value))
            except (TypeError, ValueError):
                raise ValueError(f'acoustic.{f.name} must be a number, got {value!r}') from None
        for name in ('sound_speed', 'max_range', 'burst_mean_duration'):
            if not getattr(p, name) > 0:
                raise ValueError(f'acoustic.{name} must be > 0, got {getattr(p, name)!r}')
        for name in ('frame_duration', 'bit_rate', 'reply_latency', 'range_noise_std',
                     'outlier_min', 'outlier_max'):
            if not getattr(p, name) >= 0:
                raise ValueError(f'acoustic.{name} must be >= 0, got {getattr(p, name)!r}')
        for name in ('outlier_probability', 'loss_probability'):
            if not 0.0 <= getattr(p, name) <= 1.0:
                raise ValueError(f'acoustic.{name} must be in [0, 1], got {getattr(p, name)!r}')
        for name in ('burst_loss_probability',):
            if not 0.0 <= getattr(p, name) < 1.0:
                raise ValueError(f'acoustic.{name} must be in [0, 1), got {getattr(p, name)!r}')
        for name in ('burst_mean_duration',):
            if not math.isfinite(getattr(p, name)):
                raise ValueError(f'acoustic.{name} must be finite, got {getattr(p, name)!r}')
        if p.outlier_max < p.outlier_min:
            raise ValueError('acoustic.outlier_max must be >= acoustic.outlier_min')
        return p


class BurstLoss:
    """Gilbert-Elliott bursty loss: one two-state continuous-time Markov chain per path.

    Parameters
    ----------
    probability : float
        b, long-run fraction of time a path is bad (every reception lost), in [0, 1).
    mean_duration : float
        s, mean length of a bad period (> 0).
    entropy : sequence of int
        the chains' seed: each path draws from its own generator, seeded by ``entropy`` and
        the path's two modem names, so a path's good and bad periods do not depend on which
        other paths were used, or in which order (the graph and the headless runner handle
        frames in different orders).

    Notes
    -----
    Sojourn times are exponential: bad with mean ``mean_duration``, good with mean
    ``mean_duration (1 - b) / b``, so the stationary bad fraction is b. A path seen for the
    first time starts in its stationary distribution. :meth:`bad` advances a path's chain to
    ``t``; a query earlier than the path's last one returns its current state (no rewind).
    """

    def __init__(self, probability: float, mean_duration: float,
                 entropy: Sequence[int]) -> None:
        self.entropy = [int(v) for v in entropy]
        self.restarts = 0
        self._paths: Dict[tuple, list] = {}          # path -> [bad, t_switch, generator]
        self.set(probability, mean_duration)

    def set(self, probability: float, mean_duration: Optional[float] = None) -> None:
        """Change b (and the mean bad duration); the chains are restarted when b changes."""
        if isinstance(probability, bool) or not isinstance(probability, (int, float)) or \
                not 0.0 <= float(probability) < 1.0:
            raise ValueError(f'acoustic.burst_loss_probability must be in [0, 1), got '
                             f'{probability!r}')
        if mean_duration is not None:
            if isinstance(mean_duration, bool) or not isinstance(mean_duration, (int, float)) \
                    or not (math.isfinite(mean_duration) and mean_duration > 0.0):
                raise ValueError(f'acoustic.burst_mean_duration must be > 0, got '
                                 f'{mean_duration!r}')
            self.mean_bad = float(mean_duration)
        if float(probability) != getattr(self, 'probability', None):
            self._paths.clear()
            self.restarts += 1                       # restarted chains draw afresh
        self.probability = float(probability)

    @property
    def mean_good(self) -> float:
        """Return s, the mean length of a good period (inf when bursts are off)."""
        b = self.probability
        return math.inf if b <= 0.0 else self.mean_bad * (1.0 - b) / b

    def bad(self, a: str, b: str, t: float) -> bool:
        """Return True if the path between modems ``a`` and ``b`` is bad at ``t`` (s)."""
        if self.probability <= 0.0:
            return False
        key = (a, b) if a <= b else (b, a)
        state = self._paths.get(key)
        if state is None:
            rng = np.random.default_rng([*self.entropy, self.restarts,
                                         zlib.crc32(f'{key[0]}|{key[1]}'.encode())])
            bad = bool(rng.random() < self.probability)
            state = self._paths[key] = [bad, t + self._sojourn(rng, bad), rng]
        while state[1] <= t:
            state[0] = not state[0]
            state[1] += self._sojourn(state[2], state[0])
        return state[0]

    def _sojourn(self, rng: np.random.Generator, bad: bool) -> float:
        return float(rng.exponential(self.mean_bad if bad else self.mean_good))


def _burst_entropy(rng: np.random.Generator) -> List[int]:
    """Return the bursty-loss seed derived from ``rng``'s seed (its stream untouched)."""
    seq = getattr(rng.bit_generator, 'seed_seq', None)
    if isinstance(seq, np.random.SeedSequence):
        return [*(int(v) for v in seq.generate_state(2)), 0x62757273]   # 'burs'
    return [int(rng.integers(2 ** 63))]                 # unseeded generator: one draw


@dataclass(order=True)
class _Reception:
    t_end: float
    seq: int
    t_start: float = field(compare=False)
    receiver: str = field(compare=False)
    frame: dict = field(compare=False)
    lost: bool = field(compare=False, default=False)
    cause: str = field(compare=False, default='')


class AcousticMedium:
    """Shared underwater acoustic channel between modems (see the module docstring).

    Parameters
    ----------
    params : AcousticParams
        channel parameters.
    rng : numpy.random.Generator
        noise, outlier and loss stream.
    positions : callable
        ``positions(name) -> ndarray(3)`` current modem position (m).

    Notes
    -----
    A frame dict has ``source_id``, ``destination_id`` (``''`` = broadcast), ``kind``
    (0 request, 1 reply, 2 data) and ``payload`` (bytes). :meth:`deliver` returns copies with
    ``receiver_id``, ``send_stamp`` and ``receive_stamp`` (s) added. ``stats`` counts
    ``sent``, ``delivered``, ``lost``, ``collisions``, ``half_duplex``, ``out_of_range``,
    ``outliers`` and ``replies``.
    """

    def __init__(self, params: AcousticParams, rng: np.random.Generator,
                 positions: PositionLookup) -> None:
        self.params = params
        self.rng = rng
        self.positions = positions
        self.modems: List[str] = []
        self._armed: Dict[str, bytes] = {}
        self._pending: List[_Reception] = []          # heap by t_end
        self._transmissions: Dict[str, List[tuple]] = {}   # modem -> [(start, end)]
        self._receptions: Dict[str, List[_Reception]] = {}
        self._scheduled: List[tuple] = []             # heap of (t_send, seq, frame)
        self._seq = itertools.count()
        self._outages: List[tuple] = []               # [(start, end)] s, mission events
        self.muted: set = set()                       # silenced modems (mission events)
        self.bursts = BurstLoss(params.burst_loss_probability, params.burst_mean_duration,
                                _burst_entropy(rng))
        self.stats = {k: 0 for k in ('sent', 'delivered', 'lost', 'collisions', 'half_duplex',
                                     'out_of_range', 'outliers', 'replies', 'outages',
                                     'burst_lost')}

    def add_modem(self, name: str) -> None:
        """Register a modem carried by vehicle ``name``."""
        if name not in self.modems:
            self.modems.append(name)
            self._transmissions[name] = []
            self._receptions[name] = []
            self._armed.setdefault(name, b'')

    # -- mission events (plume_sim.core.events) ------------------------------------------
    def set_loss_probability(self, probability: float) -> None:
        """Set the per-reception loss probability (0-1) from now on."""
        self.params.loss_probability = _probability('acoustic.loss_probability', probability)

    def set_outlier_probability(self, probability: float) -> None:
        """Set the multipath outlier probability (0-1) of frames sent from now on."""
        self.params.outlier_probability = _probability('acoustic.outlier_probability',
                                                       probability)

    def set_burst_loss(self, probability: float, mean_duration: Optional[float] = None) -> None:
        """Set the bursty loss (bad-time fraction 0-1, mean bad period in s) from now on."""
        self.bursts.set(probability, mean_duration)
        self.params.burst_loss_probability = self.bursts.probability
        self.params.burst_mean_duration = self.bursts.mean_bad

    def add_outage(self, start: float, end: float) -> None:
        """Lose every reception whose last bit arrives in ``[start, end)`` (s)."""
        self._outages.append(_window('acoustic outage', start, end))

    def mute(self, name: str) -> None:
        """Silence modem ``name``: it no longer transmits, receives or answers requests."""
        self.muted.add(name)

    def _in_outage(self, t: float) -> bool:
        return any(start <= t < end for start, end in self._outages)

    def duration(self, payload: bytes) -> float:
        """Return the air time (s) of a frame with ``payload`` at a receiver."""
        p = self.params
        extra = 8.0 * len(payload) / p.bit_rate if p.bit_rate > 0 else 0.0
        return p.frame_duration + extra

    def arm_reply(self, name: str, payload: bytes) -> None:
        """Set the payload that modem ``name`` sends in its automatic ranging replies."""
        self._armed[name] = bytes(payload)

    def send(self, frame: dict, t: float) -> None:
        """Hand a frame to the source modem at time ``t`` (s); it leaves at once.

        Raises
        ------
        ValueError
            if the source is not a registered modem or a field is malformed.
        """
        src = frame.get('source_id')
        if src not in self.modems:
            raise ValueError(f'acoustic: source_id {src!r} is not a modem; modems: '
                             f'{self.modems}')
        kind = int(frame.get('kind', KIND_DATA))
        if kind not in (KIND_RANGE_REQUEST, KIND_RANGE_REPLY, KIND_DATA):
            raise ValueError(f'acoustic: kind must be 0, 1 or 2, got {kind!r}')
        payload = bytes(frame.get('payload', b''))
        dest = frame.get('destination_id', '') or ''
        clean = {'source_id': src, 'destination_id': dest, 'kind': kind, 'payload': payload}
        if src in self.muted:
            return
        if kind == KIND_RANGE_REPLY and self.params.auto_reply:
            self.arm_reply(src, payload)
            return
        self._transmit(clean, t)

    def _transmit(self, frame: dict, t: float) -> None:
        p = self.params
        src = frame['source_id']
        dur = self.duration(frame['payload'])
        self._transmissions[src].append((t, t + dur))
        self.stats['sent'] += 1
        origin = np.asarray(self.positions(src), float)
        for rx in self.modems:
            if rx == src:
                continue
            distance = float(np.linalg.norm(np.asarray(self.positions(rx), float) - origin))
            if distance > p.max_range:
                self.stats['out_of_range'] += 1
                continue
            path = distance
            if self.rng.random() < p.outlier_probability:
                path += self.rng.uniform(p.outlier_min, p.outlier_max)
                self.stats['outliers'] += 1
            jitter = self.rng.normal() * math.sqrt(2.0) * p.range_noise_std / p.sound_speed
            t_start = max(t + path / p.sound_speed + jitter, t)
            rec = _Reception(t_start + dur, next(self._seq), t_start, rx,
                             {**frame, 'send_stamp': t})
            if self.rng.random() < p.loss_probability:
                rec.lost, rec.cause = True, 'loss'
            # after the independent draws, from its own stream: those are unchanged by bursts
            if self.bursts.bad(src, rx, t) and not rec.lost:
                rec.lost, rec.cause = True, 'burst'
                self.stats['burst_lost'] += 1
            self._receptions[rx].append(rec)
            heapq.heappush(self._pending, rec)

    def _schedule(self, frame: dict, t_send: float) -> None:
        heapq.heappush(self._scheduled, (t_send, next(self._seq), frame))

    def update(self, t: float) -> None:
        """Transmit the automatic replies due by time ``t`` (s)."""
        while self._scheduled and self._scheduled[0][0] <= t + 1e-12:
            t_send, _, frame = heapq.heappop(self._scheduled)
            if frame['source_id'] in self.muted:
                continue
            self.stats['replies'] += 1
            self._transmit(frame, t_send)

    def _overlaps(self, rec: _Reception) -> Optional[str]:
        for other in self._receptions[rec.receiver]:
            if other is not rec and other.t_start < rec.t_end and rec.t_start < other.t_end:
                return 'collision'
        for start, end in self._transmissions[rec.receiver]:
            if start < rec.t_end and rec.t_start < end:
                return 'half_duplex'
        for t_send, _, frame in self._scheduled:
            if frame['source_id'] == rec.receiver:
                end = t_send + self.duration(frame['payload'])
                if t_send < rec.t_end and rec.t_start < end:
                    return 'half_duplex'
        return None

    def deliver(self, t: float) -> List[dict]:
        """Return the frames whose last bit arrived by ``t`` (s) and were not lost.

        Also schedules the automatic replies to ranging requests that were delivered.
        """
        self.update(t)
        out = []
        while self._pending and self._pending[0].t_end <= t + 1e-12:
            rec = heapq.heappop(self._pending)
            if not rec.lost and rec.receiver in self.muted:
                rec.lost, rec.cause = True, 'silenced'
            elif not rec.lost and self._in_outage(rec.t_end):
                rec.lost, rec.cause = True, 'outage'
                self.stats['outages'] += 1
            if not rec.lost:
                cause = self._overlaps(rec)
                if cause:
                    rec.lost, rec.cause = True, cause
            if rec.lost:
                self.stats['lost'] += 1
                if rec.cause == 'collision':
                    self.stats['collisions'] += 1
                elif rec.cause == 'half_duplex':
                    self.stats['half_duplex'] += 1
                continue
            frame = {**rec.frame, 'receiver_id': rec.receiver, 'receive_stamp': rec.t_end}
            self.stats['delivered'] += 1
            out.append(frame)
            if (self.params.auto_reply and frame['kind'] == KIND_RANGE_REQUEST
                    and frame['destination_id'] == rec.receiver):
                reply = {'source_id': rec.receiver, 'destination_id': frame['source_id'],
                         'kind': KIND_RANGE_REPLY, 'payload': self._armed[rec.receiver]}
                self._schedule(reply, rec.t_end + self.params.reply_latency)
        self._forget(t)
        self.update(t)
        return out

    def _forget(self, t: float, horizon: float = 30.0) -> None:
        """Drop bookkeeping older than ``horizon`` s (bounded memory)."""
        cut = t - horizon
        for name in self.modems:
            self._transmissions[name] = [iv for iv in self._transmissions[name] if iv[1] > cut]
            self._receptions[name] = [r for r in self._receptions[name] if r.t_end > cut]


class RadioLinks:
    """Radio links (Khepera Wi-Fi, ASV radio) with optional loss and range limit.

    Parameters
    ----------
    rng : numpy.random.Generator
        loss stream.
    positions : callable
        ``positions(name) -> ndarray(3)`` (m).
    loss_probability : float
        independent probability that one transmission to one receiver is lost.
    max_range : float
        m, beyond this nothing is received (``inf`` by default).
    """

    def __init__(self, rng: np.random.Generator, positions: PositionLookup,
                 loss_probability: float = 0.0, max_range: float = math.inf) -> None:
        if not 0.0 <= loss_probability <= 1.0:
            raise ValueError(f'radio.loss_probability must be in [0, 1], got '
                             f'{loss_probability!r}')
        if not max_range > 0:
            raise ValueError(f'radio.max_range must be > 0, got {max_range!r}')
        self.rng = rng
        self.positions = positions
        self.loss_probability = float(loss_probability)
        self.max_range = float(max_range)
        self.stats = {'sent': 0, 'lost': 0}
        self._outages: List[tuple] = []               # [(start, end)] s, mission events
        self.muted: set = set()                       # silenced robots (mission events)

    # -- mission events (plume_sim.core.events) ------------------------------------------
    def set_loss_probability(self, probability: float) -> None:
        """Set the per-link loss probability (0-1) from now on."""
        self.loss_probability = _probability('radio.loss_probability', probability)

    def add_outage(self, start: float, end: float) -> None:
        """Lose every transmission sent in ``[start, end)`` (s)."""
        self._outages.append(_window('radio outage', start, end))

    def mute(self, name: str) -> None:
        """Silence robot ``name``: nothing it sends or should receive gets through."""
        self.muted.add(name)

    def broadcast(self, src: str, receivers, t: float) -> list:
        """Return the receivers (from ``receivers``, ``src`` excluded) a broadcast reaches."""
        return [dst for dst in receivers if dst != src and self.transmit(src, dst, t)]

    def transmit(self, src: str, dst: str, t: float) -> bool:
        """Return True if a message from ``src`` reaches ``dst`` at time ``t`` (s)."""
        self.stats['sent'] += 1
        # without a range limit every link is in range: no distance needed
        ok = self.max_range == math.inf or self._distance(src, dst) <= self.max_range
        ok = ok and self.rng.random() >= self.loss_probability
        # after the loss draw, so an outage or a silenced robot leaves the stream unchanged
        ok = ok and src not in self.muted and dst not in self.muted and \
            not (self._outages and any(start <= t < end for start, end in self._outages))
        if not ok:
            self.stats['lost'] += 1
        return ok

    def _distance(self, src: str, dst: str) -> float:
        """Distance (m) between ``src`` and ``dst``: np.linalg.norm's sqrt of the dot product."""
        diff = np.asarray(self.positions(src), float) - np.asarray(self.positions(dst), float)
        return math.sqrt(float(diff.dot(diff)))
