"""Bit-budgeted payloads piggybacked on acoustic ranging requests and replies.

The Tritech Micron data modem sends data in blocks of four characters (Tritech
0630-SOM-00001), has no addressing, no error checking and no retransmission. Everything the
follower and the leaders exchange therefore fits in **one 4-byte block** per frame:

Request (follower → leaders; both leaders listen to every request, 24.1)::

    byte 0   header: bits 7-6 addressed leader (0..3), bit 5 HAS_ODOUR, bit 4 HAS_DEPTH,
             bits 3-0 CRC-4 of the whole block (with this nibble zeroed)
    byte 1-2 follower's max-filtered odour (24.1) as an IEEE-754 half float, big-endian
    byte 3   follower depth, unsigned, 0.1 m steps (0 .. 25.5 m)

Reply (addressed leader → follower)::

    byte 0   header: bits 7-6 responder address, bit 5 HAS_CROSSWIND_SCALE,
             bit 4 HAS_VERTICAL_SCALE, bits 3-0 CRC-4
    byte 1   responder heading in one byte (11.2.3): k = round(ψ·256/2π) mod 256,
             resolution 2π/256 ≈ 0.0245 rad (1.41°)
    byte 2   crosswind scale s_cw (26.1), uniform over [0, SCALE_MAX] in 255 steps
    byte 3   vertical scale s_v (26.2), uniform over [0, SCALE_MAX] in 255 steps

Design choices (not in the thesis, which only says the heading is "compressed to 1 B"):

- The address bits exist because the Micron has no unique addressing: the master's request is
  heard by every slave, so the payload itself must say who should answer.
- A CRC-4/G-704 (polynomial x^4 + x + 1) replaces a sequence number: the modem has no
  error checking, and with one outstanding request per 2 s slot a reply cannot be confused
  with another request's.
- The odour is a half float rather than a fixed-range integer because its units depend on the
  sensor (simulated concentration, ppt freshness 24.1, ADC counts): 3 significant digits over
  6e-5 .. 65504 with no configuration to get wrong on either side. Negative values are clipped
  to 0 (a max-filtered, baseline-subtracted odour is non-negative).

Every function here is pure; :class:`PayloadError` names the field that failed.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Optional

from plume_common.angles import wrap_angle

BLOCK_BYTES = 4
"""Bytes in one Micron acoustic block; every payload here is exactly this long."""

ADDRESS_MAX = 3
"""Largest vehicle address that fits the two address bits."""

SCALE_MAX = 4.0
"""Upper end of the s_cw / s_v quantisation range (dimensionless)."""

DEPTH_STEP = 0.1
"""Follower depth quantisation step in the request (m)."""

HEADING_STEP = 2.0 * math.pi / 256.0
"""Heading quantisation step of the one-byte reply field (rad), 11.2.3."""

SCALE_STEP = SCALE_MAX / 255.0
"""Quantisation step of the scale fields (dimensionless)."""

_FLAG_A = 0x20   # HAS_ODOUR (request) / HAS_CROSSWIND_SCALE (reply)
_FLAG_B = 0x10   # HAS_DEPTH (request) / HAS_VERTICAL_SCALE (reply)


class PayloadError(ValueError):
    """A payload could not be encoded or decoded; the message names the field."""


@dataclass(frozen=True)
class RangeRequestPayload:
    """Decoded follower ranging request.

    Attributes
    ----------
    leader_address : int
        Address (0..3) of the leader asked to reply.
    max_filtered_odour : float or None
        Follower's max-filtered odour (sensor units, 24.1); None when not sent.
    depth : float or None
        Follower depth (m, positive down); None when not sent.
    """

    leader_address: int
    max_filtered_odour: Optional[float]
    depth: Optional[float]


@dataclass(frozen=True)
class RangeReplyPayload:
    """Decoded leader ranging reply.

    Attributes
    ----------
    responder_address : int
        Address (0..3) of the replying leader.
    heading : float
        Responder heading (rad, map frame, CCW from x), in (-pi, pi].
    crosswind_scale : float or None
        s_cw (26.1), dimensionless; None when not sent.
    vertical_scale : float or None
        s_v (26.2), dimensionless; None when not sent.
    """

    responder_address: int
    heading: float
    crosswind_scale: Optional[float]
    vertical_scale: Optional[float]


def crc4(data: bytes) -> int:
    """Return the CRC-4/G-704 (poly x^4 + x + 1, reflected, init 0) of ``data``.

    The catalogue check value is ``crc4(b'123456789') == 0x7``.

    Parameters
    ----------
    data : bytes
        Message bytes.

    Returns
    -------
    int
        CRC nibble, 0..15.
    """
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(8):
            # 0x0C is the bit-reversed polynomial 0b0011 (x^4 + x + 1 without x^4)
            crc = (crc >> 1) ^ 0x0C if crc & 1 else crc >> 1
    return crc & 0x0F


def encode_heading(heading: float) -> int:
    """Quantise a heading (rad) to one byte, 11.2.3.

    Parameters
    ----------
    heading : float
        Heading in rad (any real value; wrapped).

    Returns
    -------
    int
        Byte value 0..255 with 0 = 0 rad and 128 = pi.
    """
    _check_finite('heading', heading)
    return int(round(wrap_angle(heading) / HEADING_STEP)) % 256


def decode_heading(code: int) -> float:
    """Return the heading (rad, in (-pi, pi]) of a one-byte code from :func:`encode_heading`."""
    return wrap_angle(code * HEADING_STEP)


def _check_finite(field: str, value: float) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise PayloadError(f'{field}: must be a finite number, got {value!r}')


def _check_address(field: str, address: int) -> None:
    if not isinstance(address, int) or not 0 <= address <= ADDRESS_MAX:
        raise PayloadError(f'{field}: must be an int in 0..{ADDRESS_MAX}, got {address!r}')


def _encode_scale(field: str, value: float) -> int:
    _check_finite(field, value)
    if value < 0.0 or value > SCALE_MAX:
        raise PayloadError(f'{field}: {value} outside the codable range [0, {SCALE_MAX}]')
    return int(round(value / SCALE_STEP))


def _seal(block: bytearray) -> bytes:
    block[0] &= 0xF0
    block[0] |= crc4(bytes(block))
    return bytes(block)


def _open(kind: str, payload: bytes) -> bytes:
    data = bytes(payload)
    if len(data) != BLOCK_BYTES:
        raise PayloadError(f'{kind}.payload: expected {BLOCK_BYTES} bytes, got {len(data)}')
    zeroed = bytes([data[0] & 0xF0]) + data[1:]
    if crc4(zeroed) != data[0] & 0x0F:
        raise PayloadError(f'{kind}.crc: CRC-4 mismatch (corrupted block)')
    return data


def encode_request(leader_address: int, max_filtered_odour: Optional[float] = None,
                   depth: Optional[float] = None) -> bytes:
    """Encode a follower ranging request in one 4-byte block.

    Parameters
    ----------
    leader_address : int
        Address (0..3) of the leader that must reply.
    max_filtered_odour : float, optional
        Follower's max-filtered odour (sensor units, 24.1). Negative values clip to 0,
        values above the half-float range clip to 65504.
    depth : float, optional
        Follower depth (m, positive down), 0 .. 25.5 m.

    Returns
    -------
    bytes
        The 4-byte payload.
    """
    _check_address('leader_address', leader_address)
    block = bytearray(BLOCK_BYTES)
    block[0] = leader_address << 6
    if max_filtered_odour is not None:
        _check_finite('max_filtered_odour', max_filtered_odour)
        odour = min(max(float(max_filtered_odour), 0.0), 65504.0)
        block[0] |= _FLAG_A
        block[1:3] = struct.pack('>e', odour)
    if depth is not None:
        _check_finite('depth', depth)
        code = int(round(depth / DEPTH_STEP))
        if not 0 <= code <= 255:
            raise PayloadError(f'depth: {depth} m outside the codable range [0, 25.5] m')
        block[0] |= _FLAG_B
        block[3] = code
    return _seal(block)


def decode_request(payload: bytes) -> RangeRequestPayload:
    """Decode a block made by :func:`encode_request`.

    Raises
    ------
    PayloadError
        Wrong length or CRC mismatch.
    """
    data = _open('request', payload)
    odour = struct.unpack('>e', data[1:3])[0] if data[0] & _FLAG_A else None
    depth = data[3] * DEPTH_STEP if data[0] & _FLAG_B else None
    return RangeRequestPayload(leader_address=data[0] >> 6,
                               max_filtered_odour=None if odour is None else float(odour),
                               depth=depth)


def encode_reply(responder_address: int, heading: float,
                 crosswind_scale: Optional[float] = None,
                 vertical_scale: Optional[float] = None) -> bytes:
    """Encode a leader ranging reply in one 4-byte block.

    Parameters
    ----------
    responder_address : int
        Address (0..3) of the replying leader.
    heading : float
        Leader heading (rad, map frame), one byte (11.2.3).
    crosswind_scale : float, optional
        s_cw in [0, 4] (26.1).
    vertical_scale : float, optional
        s_v in [0, 4] (26.2).

    Returns
    -------
    bytes
        The 4-byte payload.
    """
    _check_address('responder_address', responder_address)
    block = bytearray(BLOCK_BYTES)
    block[0] = responder_address << 6
    block[1] = encode_heading(heading)
    if crosswind_scale is not None:
        block[0] |= _FLAG_A
        block[2] = _encode_scale('crosswind_scale', crosswind_scale)
    if vertical_scale is not None:
        block[0] |= _FLAG_B
        block[3] = _encode_scale('vertical_scale', vertical_scale)
    return _seal(block)


def decode_reply(payload: bytes) -> RangeReplyPayload:
    """Decode a block made by :func:`encode_reply`.

    Raises
    ------
    PayloadError
        Wrong length or CRC mismatch.
    """
    data = _open('reply', payload)
    return RangeReplyPayload(
        responder_address=data[0] >> 6,
        heading=decode_heading(data[1]),
        crosswind_scale=data[2] * SCALE_STEP if data[0] & _FLAG_A else None,
        vertical_scale=data[3] * SCALE_STEP if data[0] & _FLAG_B else None)
