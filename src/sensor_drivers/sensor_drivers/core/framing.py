"""Byte framing for the serial bridges: COBS + CRC-16 binary frames and checksummed NMEA lines.

Binary frame (our protocol, PROTOCOLS.md section 2; COBS and CRC-16/CCITT-FALSE as in
docs/sources.md#serial-framing)::

    on the wire:  COBS( body || crc16_le(body) ) 0x00
    body:         ver:u8 (=1) | type:u8 | seq:u8 | len:u8 | payload[len]
    crc16:        CRC-16/CCITT-FALSE over body (poly 0x1021, init 0xFFFF), little-endian

Line protocol (PROTOCOLS.md section 3, the NMEA 0183 checksum made mandatory):
``$NAME,f1,...,fn*hh`` + CR LF where ``hh`` (mandatory) is the XOR of every byte between
``$`` and ``*`` as two upper-case hex digits.

Both stream decoders never raise on input: every rejected frame or line increments exactly one
error counter, and every accepted one increments ``frames_ok`` / ``lines_ok``.
"""

from __future__ import annotations

import binascii
from dataclasses import dataclass, field
from typing import Dict, List, Sequence, Tuple

FRAME_VERSION = 1
MAX_PAYLOAD = 250
HEADER_BYTES = 4
CRC_BYTES = 2
MAX_BODY = HEADER_BYTES + MAX_PAYLOAD
# COBS adds one byte per 254 data bytes plus one; the longest legal encoded frame:
MAX_ENCODED = MAX_BODY + CRC_BYTES + (MAX_BODY + CRC_BYTES) // 254 + 1

MAX_LINE = 120
MAX_FIELDS = 24


class FramingError(ValueError):
    """A frame or line was rejected; ``kind`` names the counter it is charged to."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f'{kind}: {message}')
        self.kind = kind


def crc16(data: bytes) -> int:
    """Return CRC-16/CCITT-FALSE of ``data`` (check value of b'123456789' is 0x29B1)."""
    return binascii.crc_hqx(bytes(data), 0xFFFF)


def cobs_encode(data: bytes) -> bytes:
    """Consistent-overhead byte stuffing: return ``data`` with no zero byte (no delimiter)."""
    out = bytearray()
    block = bytearray()
    for byte in bytes(data):
        if byte == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
        else:
            block.append(byte)
            if len(block) == 254:
                out.append(255)
                out += block
                block.clear()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    """Invert :func:`cobs_encode`; raise :class:`FramingError` ('cobs') on malformed input."""
    data = bytes(data)
    out = bytearray()
    index = 0
    if not data:
        raise FramingError('cobs', 'empty frame')
    while index < len(data):
        code = data[index]
        if code == 0:
            raise FramingError('cobs', f'zero byte at offset {index}')
        end = index + code
        if end > len(data):
            raise FramingError('cobs', f'block at offset {index} runs past the end')
        chunk = data[index + 1:end]
        if 0 in chunk:
            raise FramingError('cobs', 'zero byte inside a block')
        out += chunk
        index = end
        if code != 255 and index < len(data):
            out.append(0)
    return bytes(out)


@dataclass(frozen=True)
class Frame:
    """One decoded binary frame.

    Attributes
    ----------
    type : int
        Record type (see :mod:`sensor_drivers.core.records`).
    seq : int
        Sequence number 0..255, incremented per frame per direction.
    payload : bytes
        Record payload (<= 250 bytes).
    """

    type: int
    seq: int
    payload: bytes


def encode_frame(frame_type: int, seq: int, payload: bytes) -> bytes:
    """Return the wire bytes (COBS-encoded, 0x00-terminated) of one frame."""
    payload = bytes(payload)
    if len(payload) > MAX_PAYLOAD:
        raise FramingError('length', f'payload of {len(payload)} bytes > {MAX_PAYLOAD}')
    if not (0 <= frame_type <= 255 and 0 <= seq <= 255):
        raise FramingError('header', f'type {frame_type} / seq {seq} out of u8 range')
    body = bytes([FRAME_VERSION, frame_type, seq, len(payload)]) + payload
    return cobs_encode(body + crc16(body).to_bytes(2, 'little')) + b'\x00'


def decode_frame(encoded: bytes) -> Frame:
    """Decode one COBS frame (without its 0x00 delimiter) or raise :class:`FramingError`.

    The error ``kind`` is one of 'cobs', 'short', 'crc', 'version', 'length'.
    """
    raw = cobs_decode(encoded)
    if len(raw) < HEADER_BYTES + CRC_BYTES:
        raise FramingError('short', f'{len(raw)} bytes < {HEADER_BYTES + CRC_BYTES}')
    body, crc_wire = raw[:-CRC_BYTES], int.from_bytes(raw[-CRC_BYTES:], 'little')
    if crc16(body) != crc_wire:
        raise FramingError('crc', f'crc 0x{crc_wire:04X} != 0x{crc16(body):04X}')
    if body[0] != FRAME_VERSION:
        raise FramingError('version', f'unknown version {body[0]}')
    length = body[3]
    if length > MAX_PAYLOAD or len(body) != HEADER_BYTES + length:
        raise FramingError('length', f'len field {length}, payload {len(body) - HEADER_BYTES}')
    return Frame(type=body[1], seq=body[2], payload=bytes(body[HEADER_BYTES:]))


@dataclass
class FrameDecoder:
    """Stream decoder: feed arbitrary byte chunks, get whole frames; count every failure.

    Counters (``counters`` dict): ``frames_ok``, ``cobs``, ``short``, ``crc``, ``version``,
    ``length``, ``overrun`` (no delimiter within the longest legal frame), and ``seq_gaps``
    (frames missing according to ``seq``; not a bad frame).
    """

    counters: Dict[str, int] = field(default_factory=lambda: {
        'frames_ok': 0, 'cobs': 0, 'short': 0, 'crc': 0, 'version': 0, 'length': 0,
        'overrun': 0, 'seq_gaps': 0})
    _buffer: bytearray = field(default_factory=bytearray)
    _discarding: bool = False
    _last_seq: int = -1

    BAD_KINDS = ('cobs', 'short', 'crc', 'version', 'length', 'overrun')

    @property
    def bad_frames(self) -> int:
        """Total number of rejected frames."""
        return sum(self.counters[k] for k in self.BAD_KINDS)

    def reset_stream(self) -> None:
        """Drop a partial frame (call after a reconnect)."""
        self._buffer.clear()
        self._discarding = False
        self._last_seq = -1

    def feed(self, data: bytes) -> List[Frame]:
        """Consume ``data``; return the frames completed by it, in order."""
        frames: List[Frame] = []
        for byte in bytes(data):
            if byte != 0:
                if self._discarding:
                    continue
                self._buffer.append(byte)
                if len(self._buffer) > MAX_ENCODED:
                    self.counters['overrun'] += 1
                    self._buffer.clear()
                    self._discarding = True
                continue
            # delimiter
            if self._discarding:
                self._discarding = False
                continue
            if not self._buffer:
                continue  # idle delimiters are allowed between frames
            chunk = bytes(self._buffer)
            self._buffer.clear()
            try:
                frame = decode_frame(chunk)
            except FramingError as error:
                self.counters[error.kind] += 1
                continue
            self.counters['frames_ok'] += 1
            if self._last_seq >= 0:
                self.counters['seq_gaps'] += (frame.seq - self._last_seq - 1) % 256
            self._last_seq = frame.seq
            frames.append(frame)
        return frames


def nmea_checksum(body: str) -> int:
    """XOR of the bytes of ``body`` (the text between ``$`` and ``*``)."""
    value = 0
    for byte in body.encode('ascii'):
        value ^= byte
    return value


def encode_sentence(name: str, fields: Sequence[object]) -> bytes:
    """Return ``$NAME,f1,...*hh`` + CR LF as bytes (fields formatted with ``str``)."""
    body = ','.join([name] + [str(f) for f in fields])
    return f'${body}*{nmea_checksum(body):02X}\r\n'.encode('ascii')


def parse_sentence(line: bytes) -> Tuple[str, List[str]]:
    """Parse one line (with or without CR/LF) into ``(name, fields)``.

    Raises :class:`FramingError` with kind 'too_long', 'malformed', 'no_checksum' or
    'checksum'.
    """
    line = bytes(line).rstrip(b'\r\n')
    if len(line) > MAX_LINE:
        raise FramingError('too_long', f'{len(line)} bytes > {MAX_LINE}')
    if not line.startswith(b'$'):
        raise FramingError('malformed', 'no leading $')
    try:
        text = line.decode('ascii')
    except UnicodeDecodeError:
        raise FramingError('malformed', 'non-ASCII byte') from None
    star = text.rfind('*')
    if star < 0:
        raise FramingError('no_checksum', 'missing *hh checksum')
    body, given = text[1:star], text[star + 1:]
    if len(given) != 2 or any(c not in '0123456789ABCDEFabcdef' for c in given):
        raise FramingError('checksum', f'bad checksum field {given!r}')
    if int(given, 16) != nmea_checksum(body):
        raise FramingError('checksum', f'checksum {given} != {nmea_checksum(body):02X}')
    if '$' in body or '*' in body:
        raise FramingError('malformed', 'stray $ or * inside the sentence')
    parts = body.split(',')
    if len(parts) > MAX_FIELDS + 1 or not parts[0]:
        raise FramingError('malformed', f'{len(parts)} fields or empty name')
    return parts[0], parts[1:]


@dataclass
class LineDecoder:
    """Stream decoder for checksummed NMEA-style lines; resynchronises on ``$``.

    Counters: ``lines_ok``, ``too_long``, ``malformed``, ``no_checksum``, ``checksum``.
    Bytes before a ``$`` are skipped without being counted (line noise between sentences);
    a ``$`` inside an unfinished line counts the unfinished one as 'malformed'.
    """

    counters: Dict[str, int] = field(default_factory=lambda: {
        'lines_ok': 0, 'too_long': 0, 'malformed': 0, 'no_checksum': 0, 'checksum': 0})
    _buffer: bytearray = field(default_factory=bytearray)
    _in_line: bool = False
    _overlong: bool = False

    BAD_KINDS = ('too_long', 'malformed', 'no_checksum', 'checksum')

    @property
    def bad_frames(self) -> int:
        """Total number of rejected lines."""
        return sum(self.counters[k] for k in self.BAD_KINDS)

    def reset_stream(self) -> None:
        """Drop a partial line (call after a reconnect)."""
        self._buffer.clear()
        self._in_line = False
        self._overlong = False

    def feed(self, data: bytes) -> List[Tuple[str, List[str]]]:
        """Consume ``data``; return the ``(name, fields)`` of every line it completes."""
        out: List[Tuple[str, List[str]]] = []
        for byte in bytes(data):
            if byte == 0x24:  # '$'
                if self._in_line:
                    self.counters['too_long' if self._overlong else 'malformed'] += 1
                self._buffer = bytearray(b'$')
                self._in_line = True
                self._overlong = False
                continue
            if not self._in_line:
                continue
            if byte in (0x0A, 0x0D):
                if len(self._buffer) > 1 or self._overlong:
                    if self._overlong:
                        self.counters['too_long'] += 1
                    else:
                        try:
                            out.append(parse_sentence(bytes(self._buffer)))
                            self.counters['lines_ok'] += 1
                        except FramingError as error:
                            self.counters[error.kind] += 1
                else:
                    self.counters['malformed'] += 1
                self._buffer.clear()
                self._in_line = False
                self._overlong = False
                continue
            if self._overlong:
                continue
            self._buffer.append(byte)
            if len(self._buffer) > MAX_LINE:
                self._overlong = True
                self._buffer.clear()
        return out
