r"""Tritech Micron data modem: serial protocol core and the simulated modem core.

What is public (the Tritech manual and the ENSTA Bretagne driver, docs/sources.md#micron-modem):
40 bit/s, data in 4-character acoustic blocks (NUL-padded after a 2 s idle timeout), a 256-byte
internal buffer, no addressing (a slave only talks to the master, the master broadcasts), no
error checking, an RNG ranging function (+-0.2 m), and, from the ENSTA Bretagne MOOS driver,
ranging by writing ``rng\\n`` with the reply ``Range=<x>m`` or ``RangeTMO``. Everything else
below is OUR protocol choice, documented in PROTOCOLS.md and to be confirmed on hardware:

- data mode at 9600 baud; the host only ever writes whole 4-byte blocks, so the modem never
  pads (no 2 s wait);
- modem -> host: received acoustic data arrive as raw 4-byte blocks; ASCII replies are lines
  ``Range=<metres>m``, ``RangeTMO`` or ``%...`` (mode replies such as ``%VR09TR``), ended by
  LF (CR optional). The stream parser takes an ASCII reply when the bytes at a block boundary
  start one of those prefixes; anything else is a block. Payloads whose first bytes spell a
  prefix would be misread; the follower's payload CRC-4 then rejects them (counted);
- master (follower): ``request_range`` writes the 4-byte request block, then ``rng\\n``. The
  first block received after a request, within ``reply_wait`` s of the ``Range=`` line, is the
  slave's piggybacked reply;
- slave (leader): every block received is a request (only the master talks to a slave); with
  ``auto_reply`` the driver writes the armed 4-byte reply block at once.

Bit budget: one block = 32 bits = 0.8 s at 40 bit/s; the host-side buffer model refuses data
that would overflow the modem's 256 bytes (drained at 5 byte/s).

Resynchronisation: the block stream has no delimiter, so one stray (or lost) byte would shift
every later block boundary. :class:`MicronStreamParser` restores the boundaries three ways,
each counted (``stray_bytes``, ``resyncs``):

- idle gap: the four bytes of a block leave the modem together (4 ms at 9600 baud) and blocks
  are 0.8 s of air time apart, so a partial block still waiting ``block_gap`` s later is a
  fragment and is dropped;
- reply lines: ``Range`` found one to three bytes into a block boundary means the bytes before
  it are stray;
- CRC-4 (when ``block_valid`` is given; the serial modem driver uses :func:`block_crc_ok`,
  since every block of our protocol carries the payload CRC-4): after ``resync_blocks``
  invalid blocks in a row, the offset (1..3 bytes) at which every complete block of that run
  is valid becomes the new boundary. The blocks of the run are lost (published as received).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

from plume_common.payload import crc4, decode_reply, PayloadError

BLOCK_BYTES = 4
BUFFER_BYTES = 256
BIT_RATE = 40.0
RANGE_COMMAND = b'rng\n'
MAX_REPLY_LINE = 40

KIND_RANGE_REQUEST = 0
KIND_RANGE_REPLY = 1
KIND_DATA = 2


MAX_ID_LENGTH = 64
"""Longest vehicle name accepted in a frame's source or destination."""


def frame_problem(kind: int, payload: bytes, destination: str = '') -> Optional[str]:
    """Why a frame handed to a modem driver cannot be sent, or ``None``."""
    if kind not in (KIND_RANGE_REQUEST, KIND_RANGE_REPLY, KIND_DATA):
        return 'frame_kind'
    if len(payload) > BUFFER_BYTES:
        return 'frame_too_long'
    if len(destination) > MAX_ID_LENGTH:
        return 'frame_destination'
    return None


def block_crc_ok(block: bytes) -> bool:
    """True when a 4-byte block carries a valid CRC-4 (low nibble of byte 0, plume payloads)."""
    if len(block) != BLOCK_BYTES:
        return False
    return crc4(bytes([block[0] & 0xF0]) + bytes(block[1:])) == block[0] & 0x0F


def pad_blocks(payload: bytes) -> bytes:
    """Pad ``payload`` with NULs to a whole number of 4-byte blocks (at least one)."""
    payload = bytes(payload)
    remainder = len(payload) % BLOCK_BYTES
    if remainder or not payload:
        payload += b'\x00' * (BLOCK_BYTES - remainder)
    return payload


def air_time(n_bytes: int, bit_rate: float = BIT_RATE) -> float:
    """Seconds of acoustic transmission for ``n_bytes`` (whole blocks) at ``bit_rate``."""
    blocks = math.ceil(max(n_bytes, 1) / BLOCK_BYTES)
    return blocks * BLOCK_BYTES * 8.0 / bit_rate


@dataclass
class ModemEvent:
    """Something the modem reported.

    Attributes
    ----------
    kind : str
        ``rx`` (a data block), ``range`` (a completed ranging exchange), ``timeout`` (RangeTMO
        or no reply), ``reply`` (ASCII mode reply).
    t : float
        s, host time of the event.
    payload : bytes
        Block bytes (``rx``; reply payload for ``range``, may be empty).
    range : float
        m, for ``range`` events.
    round_trip_time : float
        s, request write to ``Range=`` line, for ``range`` events.
    text : str
        The ASCII reply (``reply`` events).
    """

    kind: str
    t: float
    payload: bytes = b''
    range: float = math.nan
    round_trip_time: float = math.nan
    text: str = ''


class MicronStreamParser:
    """Split the modem's serial output into 4-byte blocks and ASCII reply lines.

    Counters: ``blocks``, ``ranges``, ``range_timeouts``, ``mode_replies``, ``bad_replies``
    (unparsable or over-long ASCII line), ``stray_bytes`` and ``resyncs`` (see the module
    docstring).

    Parameters
    ----------
    block_valid : callable, optional
        ``block -> bool``; enables the CRC resynchronisation.
    block_gap : float
        s, a partial block older than this when more bytes arrive is dropped (needs the
        receive times given to :meth:`feed`).
    resync_blocks : int
        Invalid blocks in a row before a new boundary is searched (>= 2).
    """

    def __init__(self, block_valid: Optional[Callable[[bytes], bool]] = None,
                 block_gap: float = 0.2, resync_blocks: int = 4) -> None:
        if resync_blocks < 2 or not block_gap > 0:
            raise ValueError('resync_blocks must be >= 2 and block_gap > 0 s')
        self.buffer = bytearray()
        self.expect_mode_reply = False
        self.block_valid = block_valid
        self.block_gap = float(block_gap)
        self.resync_blocks = int(resync_blocks)
        self.last_t: Optional[float] = None
        self.invalid_run = bytearray()
        self.skip = 0
        self.counters: Dict[str, int] = {'blocks': 0, 'ranges': 0, 'range_timeouts': 0,
                                         'mode_replies': 0, 'bad_replies': 0,
                                         'stray_bytes': 0, 'resyncs': 0}

    @property
    def bad_frames(self) -> int:
        """Rejected reply lines."""
        return self.counters['bad_replies']

    def reset_stream(self) -> None:
        """Drop partial input (after a reconnect)."""
        self.buffer.clear()
        self.invalid_run.clear()
        self.skip = 0

    def _line_start(self) -> bool:
        return self.buffer.startswith(b'Range') or (
            self.expect_mode_reply and self.buffer.startswith(b'%')) or (
            len(self.buffer) < 5 and b'Range'.startswith(bytes(self.buffer)))

    def _drop(self, count: int) -> None:
        del self.buffer[:count]
        self.counters['stray_bytes'] += count

    def feed(self, data: bytes, t: Optional[float] = None) -> List[tuple]:
        """Split modem output received at ``t`` (s, optional) into items.

        Returns a list of ``('block', bytes)``, ``('range', metres)``, ``('timeout', None)``
        and ``('reply', text)`` items completed by ``data``. A ``%`` line is only recognised
        while ``expect_mode_reply`` is set (after a mode command), because a follower payload
        may well start with 0x25.
        """
        if (t is not None and self.last_t is not None and self.buffer and
                t - self.last_t > self.block_gap and not self._line_start()):
            self._drop(len(self.buffer))   # a fragment: the rest of its block never came
        if t is not None:
            self.last_t = t
        self.buffer += bytes(data)
        out: List[tuple] = []
        while self.buffer:
            if self.skip:
                count = min(self.skip, len(self.buffer))
                self._drop(count)
                self.skip -= count
                continue
            found = self.buffer.find(b'Range', 1, BLOCK_BYTES + 4)
            if 0 < found < BLOCK_BYTES:
                self._drop(found)          # stray bytes in front of a reply line
                continue
            line_start = self.buffer.startswith(b'Range') or (
                self.expect_mode_reply and self.buffer.startswith(b'%'))
            if line_start:
                end = self.buffer.find(b'\n')
                if end < 0:
                    if len(self.buffer) > MAX_REPLY_LINE:
                        self.counters['bad_replies'] += 1
                        del self.buffer[:MAX_REPLY_LINE]
                        continue
                    break
                line = bytes(self.buffer[:end]).rstrip(b'\r')
                del self.buffer[:end + 1]
                item = self._reply(line)
                if item is not None:
                    out.append(item)
                continue
            if len(self.buffer) < 5 and b'Range'.startswith(bytes(self.buffer)):
                break  # may still become "Range..."; decide when more bytes arrive
            if len(self.buffer) < BLOCK_BYTES:
                break
            block = bytes(self.buffer[:BLOCK_BYTES])
            out.append(('block', block))
            del self.buffer[:BLOCK_BYTES]
            self.counters['blocks'] += 1
            self._check_alignment(block)
        return out

    def _check_alignment(self, block: bytes) -> None:
        if self.block_valid is None:
            return
        if self.block_valid(block):
            self.invalid_run.clear()
            return
        self.invalid_run += block
        if len(self.invalid_run) < BLOCK_BYTES * self.resync_blocks:
            return
        run = bytes(self.invalid_run)
        for shift in range(1, BLOCK_BYTES):
            blocks = [run[k:k + BLOCK_BYTES]
                      for k in range(shift, len(run) - BLOCK_BYTES + 1, BLOCK_BYTES)]
            if all(self.block_valid(b) for b in blocks):
                self.skip = shift           # the next boundary is ``shift`` bytes later
                self.counters['resyncs'] += 1
                self.invalid_run.clear()
                return
        del self.invalid_run[:BLOCK_BYTES]   # slide: look again after the next block

    def _reply(self, line: bytes) -> Optional[tuple]:
        if len(line) > MAX_REPLY_LINE:
            self.counters['bad_replies'] += 1
            return None
        try:
            text = line.decode('ascii')
        except UnicodeDecodeError:
            self.counters['bad_replies'] += 1
            return None
        if text == 'RangeTMO':
            self.counters['range_timeouts'] += 1
            return ('timeout', None)
        if text.startswith('Range=') and text.endswith('m'):
            try:
                value = float(text[6:-1])
            except ValueError:
                value = math.nan
            if math.isfinite(value) and 0.0 <= value <= 10000.0:
                self.counters['ranges'] += 1
                return ('range', value)
        elif text.startswith('%') and 2 <= len(text) <= 16 and text[1:].isalnum():
            self.counters['mode_replies'] += 1
            self.expect_mode_reply = False
            return ('reply', text)
        self.counters['bad_replies'] += 1
        return None


@dataclass
class _PendingRange:
    t_request: float
    destination: str
    t_range: Optional[float] = None
    range: float = math.nan
    reply: Optional[bytes] = None


@dataclass
class MicronModemCore:
    """Host-side state machine of one Micron modem on a serial line.

    Parameters
    ----------
    role : str
        ``master`` (follower: asks for ranges) or ``slave`` (leader: answers).
    reply_wait : float
        s, how long after the ``Range=`` line (or a reply block) to wait for the other half.
    range_timeout : float
        s, a request with no ``Range=`` line after this is reported as a timeout.
    auto_reply : bool
        Slave only: write the armed reply block as soon as a request block arrives.
    bit_rate : float
        bit/s of the acoustic link (buffer drain model).
    block_check : bool
        Resynchronise the block stream on the payload CRC-4 (:func:`block_crc_ok`); the
        parser's idle-gap and reply-line resynchronisation are always on.
    """

    role: str = 'master'
    reply_wait: float = 1.0
    range_timeout: float = 6.0
    auto_reply: bool = True
    bit_rate: float = BIT_RATE
    block_check: bool = True
    parser: MicronStreamParser = field(default_factory=MicronStreamParser)
    armed_reply: bytes = b'\x00' * BLOCK_BYTES
    buffered_bytes: float = 0.0
    last_drain_t: Optional[float] = None
    pending: Optional[_PendingRange] = None
    counters: Dict[str, int] = field(default_factory=lambda: {
        'tx_blocks': 0, 'buffer_overflows': 0, 'requests': 0, 'replies_sent': 0,
        'ranges': 0, 'range_timeouts': 0, 'busy_rejections': 0})

    def __post_init__(self) -> None:
        if self.role not in ('master', 'slave'):
            raise ValueError(f"role: must be 'master' or 'slave', got {self.role!r}")
        if self.reply_wait < 0 or self.range_timeout <= 0:
            raise ValueError('reply_wait must be >= 0 s and range_timeout > 0 s')
        if self.block_check and self.parser.block_valid is None:
            self.parser.block_valid = block_crc_ok

    def _drain(self, t: float) -> None:
        if self.last_drain_t is not None:
            self.buffered_bytes = max(
                0.0, self.buffered_bytes - (t - self.last_drain_t) * self.bit_rate / 8.0)
        self.last_drain_t = t

    def send_data(self, payload: bytes, t: float) -> Optional[bytes]:
        """Return the bytes to write for a data payload, or None if the buffer would overflow."""
        self._drain(t)
        block = pad_blocks(payload)
        if self.buffered_bytes + len(block) > BUFFER_BYTES:
            self.counters['buffer_overflows'] += 1
            return None
        self.buffered_bytes += len(block)
        self.counters['tx_blocks'] += len(block) // BLOCK_BYTES
        return block

    def request_range(self, payload: bytes, destination: str, t: float) -> Optional[bytes]:
        """Master: bytes that send the request block and start a ranging exchange."""
        if self.role != 'master':
            raise ValueError('request_range: only the master modem asks for ranges')
        if self.pending is not None:
            self.counters['busy_rejections'] += 1
            return None
        block = self.send_data(payload[:BLOCK_BYTES], t)
        if block is None:
            return None
        self.pending = _PendingRange(t, destination)
        self.counters['requests'] += 1
        return block + RANGE_COMMAND

    def mode_command(self) -> bytes:
        """Bytes that switch the modem to this role (``%MS`` master, ``%SL`` slave)."""
        self.parser.expect_mode_reply = True
        return b'%MS\n' if self.role == 'master' else b'%SL\n'

    def arm_reply(self, payload: bytes) -> None:
        """Slave: set the 4-byte block sent in answer to the next requests."""
        self.armed_reply = pad_blocks(payload[:BLOCK_BYTES])

    def on_bytes(self, data: bytes, t: float) -> tuple:
        """Consume modem output at time ``t`` (s); return ``(events, bytes_to_write)``."""
        events: List[ModemEvent] = []
        to_write = b''
        for kind, value in self.parser.feed(data, t):
            if kind == 'block':
                if self.role == 'slave':
                    events.append(ModemEvent('rx', t, payload=value))
                    if self.auto_reply:
                        block = self.send_data(self.armed_reply, t)
                        if block is not None:
                            to_write += block
                            self.counters['replies_sent'] += 1
                elif self.pending is not None and self.pending.reply is None:
                    self.pending.reply = value
                else:
                    events.append(ModemEvent('rx', t, payload=value))
            elif kind == 'range' and self.pending is not None:
                self.pending.t_range, self.pending.range = t, value
            elif kind == 'timeout' and self.pending is not None:
                events.append(ModemEvent('timeout', t, text=self.pending.destination))
                self.counters['range_timeouts'] += 1
                self.pending = None
            elif kind == 'reply':
                events.append(ModemEvent('reply', t, text=value))
        events += self.poll(t)
        return events, to_write

    def poll(self, t: float) -> List[ModemEvent]:
        """Complete or time out the pending ranging exchange at time ``t`` (s)."""
        pending = self.pending
        if pending is None:
            return []
        if pending.t_range is not None and (pending.reply is not None or
                                            t - pending.t_range >= self.reply_wait):
            self.pending = None
            self.counters['ranges'] += 1
            return [ModemEvent('range', t, payload=pending.reply or b'', range=pending.range,
                               round_trip_time=pending.t_range - pending.t_request,
                               text=pending.destination)]
        if pending.t_range is None and t - pending.t_request >= self.range_timeout:
            self.pending = None
            self.counters['range_timeouts'] += 1
            return [ModemEvent('timeout', t, text=pending.destination)]
        return []


class SimModemCore:
    """Simulated modem: frames to/from the world's acoustic medium, ranges from timestamps.

    The world (plume_sim ``AcousticMedium``) carries frames with time of flight, noise,
    outliers, loss, half duplex and transponder replies (``reply_latency`` after the request's
    last bit). The range of a reply carrying the world's ``send_stamp`` is its one-way time,
    ``r = c (t_rx - t_reply_sent - d_reply)``, with the air time
    ``d = frame_duration + 8 len(payload) / bit_rate``. Deviation from a two-way range: the
    world stamps a request with its own time when it processes it, which can lag this node's
    clock by a step or more, and ``c * dt / 2`` is 24 m at 32 ms; the reply leg only uses the
    world's stamps. Its noise is one leg's (sqrt(2) x the world's two-way range_noise_std).
    Without a reply send stamp: ``t_rx - t_tx = 2 r / c + d_request + d_reply +
    reply_latency``.

    Parameters
    ----------
    own_id : str
        This vehicle's name (the world's modem name).
    sound_speed : float
        m/s, sound speed used for the conversion.
    reply_latency : float
        s, transponder turnaround of the world's medium.
    frame_duration : float
        s, fixed air time of a frame.
    bit_rate : float
        bit/s used for the payload air time (0 = none, as the world's default).
    range_timeout : float
        s, a request with no reply after this counts as a missing reply.
    """

    def __init__(self, own_id: str, sound_speed: float = 1500.0, reply_latency: float = 0.5,
                 frame_duration: float = 0.05, bit_rate: float = 0.0,
                 range_timeout: float = 6.0) -> None:
        if sound_speed <= 0:
            raise ValueError(f'sound_speed: must be > 0 m/s, got {sound_speed}')
        self.own_id = own_id
        self.sound_speed = float(sound_speed)
        self.reply_latency = float(reply_latency)
        self.frame_duration = float(frame_duration)
        self.bit_rate = float(bit_rate)
        self.range_timeout = float(range_timeout)
        self.pending: Dict[str, tuple] = {}  # destination -> (t_send, request payload)
        self.counters = {'tx': 0, 'rx': 0, 'ranges': 0, 'range_timeouts': 0, 'foreign': 0}

    def duration(self, payload: bytes) -> float:
        """Air time (s) of a frame carrying ``payload``, as the world computes it."""
        extra = 8.0 * len(payload) / self.bit_rate if self.bit_rate > 0 else 0.0
        return self.frame_duration + extra

    def transmit(self, destination: str, kind: int, payload: bytes, t: float) -> dict:
        """Return the frame dict to hand to the world for a frame sent at ``t`` (s)."""
        self.counters['tx'] += 1
        if kind == KIND_RANGE_REQUEST:
            self.pending[destination] = (t, bytes(payload))
        return {'source_id': self.own_id, 'destination_id': destination, 'kind': int(kind),
                'payload': bytes(payload), 'send_stamp': t}

    def receive(self, frame: dict) -> List[ModemEvent]:
        """Handle one frame delivered by the world; return ``rx`` and ``range`` events.

        ``frame`` has ``source_id``, ``destination_id``, ``kind``, ``payload``,
        ``send_stamp`` and ``receive_stamp`` (s); ``receiver_id`` if set must be ``own_id``.
        """
        receiver = frame.get('receiver_id', self.own_id)
        if receiver and receiver != self.own_id:
            self.counters['foreign'] += 1
            return []
        t_rx = float(frame['receive_stamp'])
        payload = bytes(frame.get('payload', b''))
        events = [ModemEvent('rx', t_rx, payload=payload, text=frame.get('source_id', ''))]
        self.counters['rx'] += 1
        source = frame.get('source_id', '')
        if (int(frame.get('kind', KIND_DATA)) == KIND_RANGE_REPLY and source in self.pending
                and frame.get('destination_id', '') == self.own_id):
            t_tx, request = self.pending.pop(source)
            round_trip = t_rx - t_tx
            t_reply_sent = float(frame.get('send_stamp', 0.0) or 0.0)
            if t_reply_sent > 0.0:
                # one-way time of the reply leg, from the world's own stamps: immune to the
                # lag between this node's clock and the world's when the request left
                one_way = t_rx - t_reply_sent - self.duration(payload)
            else:
                flight = round_trip - self.reply_latency - self.duration(request) - \
                    self.duration(payload)
                one_way = flight / 2.0
            one_way = max(one_way, 0.0)
            self.counters['ranges'] += 1
            events.append(ModemEvent('range', t_rx, payload=payload,
                                     range=self.sound_speed * one_way,
                                     round_trip_time=round_trip, text=source))
        return events

    def poll(self, t: float) -> List[ModemEvent]:
        """Report requests older than ``range_timeout`` as ``timeout`` events."""
        events = []
        for destination, (t_tx, _) in list(self.pending.items()):
            if t - t_tx >= self.range_timeout:
                del self.pending[destination]
                self.counters['range_timeouts'] += 1
                events.append(ModemEvent('timeout', t, text=destination))
        return events


def decode_reply_fields(payload: bytes) -> Dict[str, Optional[float]]:
    """Decode a reply payload with the shared codec (``plume_common.payload``).

    Returns a dict with ``heading``, ``crosswind_scale``, ``vertical_scale`` (None when absent
    or undecodable); the raw payload is always published as well.
    """
    empty = {'heading': None, 'crosswind_scale': None, 'vertical_scale': None}
    try:
        reply = decode_reply(bytes(payload))
    except (PayloadError, ValueError):
        return empty
    return {'heading': reply.heading, 'crosswind_scale': reply.crosswind_scale,
            'vertical_scale': reply.vertical_scale}
