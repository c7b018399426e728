"""Board records carried in the binary frames and the NMEA lines (PROTOCOLS.md sections 2, 3).

Every binary record payload starts with ``t_ms:u32`` (board time, ms, wraps) and is
little-endian. Decoders raise :class:`RecordError` (a :class:`FramingError` of kind 'payload')
on a wrong length or an out-of-range field, so stream users count it as a bad frame.

Record types (board -> host unless noted):

====  ============  ======================================================================
type  name          payload after t_ms
====  ============  ======================================================================
0x10  WIND_RAW      sample:u16, ntc[6]:u16 (raw ADC)
0x12  WIND_DIR      sample:u16, angle:u16 (0x4000 = 360 deg), loglik:i32 (Q16.16)
0x20  ODOR_VOC      sample:u16, voc[3]:u16 (raw), pump[3]:u16 (0 = max, 4096 = off)
0x30  RAB_RAW       sample:u16, sender_id:u8 (0..31), rssi[8]:i16
0x40  MODEM_RX      n:u8, bytes[n]
0x41  MODEM_RANGE   range_mm:u16, ok:u8
0x50  SALINITY      sample:u16, salinity:f32 (ppt), temperature:f32 (degC), cond:f32 (S/m)
0x7E  ACK           acked_seq:u8, status:u8 (0 = ok)
0x7F  STATUS        fw_version:u16, uptime_ms:u32, err_flags:u16, overruns:u16
0x01  CMD_STREAM    (host -> board) enable:u8 (0 stop, 1 stream), interval_ms:u16
0x02  CMD_PUMP      (host -> board) pump_id:u16, speed:u16
====  ============  ======================================================================

0x11, 0x13, 0x14, 0x21 and 0x31 are reserved (layouts in PROTOCOLS.md section 2); the host does
the direction estimate (wind log-likelihood) and the IR range/bearing model itself, so those
on-board results are not needed here.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Tuple, Union

from sensor_drivers.core.framing import Frame, FramingError, encode_frame

WIND_RAW = 0x10
WIND_DIR = 0x12
ODOR_VOC = 0x20
RAB_RAW = 0x30
MODEM_RX = 0x40
MODEM_RANGE = 0x41
SALINITY = 0x50
ACK = 0x7E
STATUS = 0x7F
CMD_STREAM = 0x01
CMD_PUMP = 0x02

ANGLE_ONE_TURN = 0x4000  # 14-bit angle: 0x4000 = 2 pi (register 0x98)
PUMP_OFF = 4096          # pump speed code: 0 fastest, 4096 off (odour board register 0x8c)
RSSI_LIMIT = 17000       # |RSSI| above this is "weird I2C corrupt data" (toolbox)


class RecordError(FramingError):
    """A frame passed CRC but its payload does not match its record type."""

    def __init__(self, message: str) -> None:
        super().__init__('payload', message)


@dataclass(frozen=True)
class WindRaw:
    """Raw thermistor sample: board time (ms), sample counter, six raw NTC ADC values."""

    t_ms: int
    sample: int
    ntc: Tuple[int, ...]


@dataclass(frozen=True)
class WindDir:
    """On-board direction estimate: angle (rad) and log-likelihood."""

    t_ms: int
    sample: int
    angle: float
    log_likelihood: float


@dataclass(frozen=True)
class OdourVoc:
    """VOC sample: three raw sensor values and three pump speed codes."""

    t_ms: int
    sample: int
    voc: Tuple[int, ...]
    pump: Tuple[int, ...]


@dataclass(frozen=True)
class RabRaw:
    """IR board stream block: sender id and eight receiver-sector strengths."""

    t_ms: int
    sample: int
    sender_id: int
    rssi: Tuple[int, ...]


@dataclass(frozen=True)
class SalinitySample:
    """Salinity probe sample: ppt, degC, S/m."""

    t_ms: int
    sample: int
    salinity: float
    temperature: float
    conductivity: float


@dataclass(frozen=True)
class Status:
    """Board heartbeat."""

    t_ms: int
    fw_version: int
    uptime_ms: int
    err_flags: int
    overruns: int


@dataclass(frozen=True)
class Ack:
    """Acknowledgement of a host command."""

    t_ms: int
    acked_seq: int
    status: int


Record = Union[WindRaw, WindDir, OdourVoc, RabRaw, SalinitySample, Status, Ack]

_LAYOUTS = {
    WIND_RAW: struct.Struct('<IH6H'),
    WIND_DIR: struct.Struct('<IHHi'),
    ODOR_VOC: struct.Struct('<IH3H3H'),
    RAB_RAW: struct.Struct('<IHB8h'),
    SALINITY: struct.Struct('<IHfff'),
    STATUS: struct.Struct('<IHIHH'),
    ACK: struct.Struct('<IBB'),
}


def encode_record(record: Record) -> Tuple[int, bytes]:
    """Return ``(type, payload)`` for a record (inverse of :func:`decode_record`)."""
    if isinstance(record, WindRaw):
        return WIND_RAW, _LAYOUTS[WIND_RAW].pack(record.t_ms, record.sample, *record.ntc)
    if isinstance(record, WindDir):
        angle = round(record.angle / (2 * 3.141592653589793) * ANGLE_ONE_TURN) % ANGLE_ONE_TURN
        return WIND_DIR, _LAYOUTS[WIND_DIR].pack(record.t_ms, record.sample, angle,
                                                 round(record.log_likelihood * 65536))
    if isinstance(record, OdourVoc):
        return ODOR_VOC, _LAYOUTS[ODOR_VOC].pack(record.t_ms, record.sample, *record.voc,
                                                 *record.pump)
    if isinstance(record, RabRaw):
        return RAB_RAW, _LAYOUTS[RAB_RAW].pack(record.t_ms, record.sample, record.sender_id,
                                               *record.rssi)
    if isinstance(record, SalinitySample):
        return SALINITY, _LAYOUTS[SALINITY].pack(record.t_ms, record.sample, record.salinity,
                                                 record.temperature, record.conductivity)
    if isinstance(record, Status):
        return STATUS, _LAYOUTS[STATUS].pack(record.t_ms, record.fw_version, record.uptime_ms,
                                             record.err_flags, record.overruns)
    if isinstance(record, Ack):
        return ACK, _LAYOUTS[ACK].pack(record.t_ms, record.acked_seq, record.status)
    raise TypeError(f'not a record: {record!r}')


def record_frame(record: Record, seq: int) -> bytes:
    """Return the wire bytes of ``record`` in one binary frame with sequence number ``seq``."""
    frame_type, payload = encode_record(record)
    return encode_frame(frame_type, seq % 256, payload)


def stream_command(seq: int, enable: bool = True, interval_ms: int = 50) -> bytes:
    """Host -> board CMD_STREAM frame: start/stop streaming every ``interval_ms`` ms."""
    if not 1 <= interval_ms <= 0xFFFF:
        raise ValueError(f'sample_interval_ms: must be 1..65535, got {interval_ms}')
    return encode_frame(CMD_STREAM, seq % 256, struct.pack('<BH', int(enable), interval_ms))


def pump_command(seq: int, pump_id: int, speed: int) -> bytes:
    """Host -> board CMD_PUMP frame (speed code 0 fastest .. 4096 off)."""
    if not 0 <= speed <= PUMP_OFF:
        raise ValueError(f'pump_speed: must be 0..{PUMP_OFF}, got {speed}')
    if pump_id not in (0, 1, 2):
        raise ValueError(f'pump_id: must be 0 (back), 1 (middle) or 2 (front), got {pump_id}')
    return encode_frame(CMD_PUMP, seq % 256, struct.pack('<HH', pump_id, speed))


def decode_record(frame: Frame) -> Record:
    """Decode the payload of ``frame`` by its type; raise :class:`RecordError` if invalid."""
    layout = _LAYOUTS.get(frame.type)
    if layout is None:
        raise RecordError(f'unknown record type 0x{frame.type:02X}')
    if len(frame.payload) != layout.size:
        raise RecordError(f'type 0x{frame.type:02X}: {len(frame.payload)} bytes, '
                          f'expected {layout.size}')
    values = layout.unpack(frame.payload)
    if frame.type == WIND_RAW:
        return WindRaw(values[0], values[1], tuple(values[2:8]))
    if frame.type == WIND_DIR:
        if values[2] >= ANGLE_ONE_TURN:
            raise RecordError(f'WIND_DIR.angle {values[2]} >= 0x4000')
        return WindDir(values[0], values[1], values[2] / ANGLE_ONE_TURN * 2 * 3.141592653589793,
                       values[3] / 65536.0)
    if frame.type == ODOR_VOC:
        if any(p > PUMP_OFF for p in values[5:8]):
            raise RecordError(f'ODOR_VOC.pump {values[5:8]} > {PUMP_OFF}')
        return OdourVoc(values[0], values[1], tuple(values[2:5]), tuple(values[5:8]))
    if frame.type == RAB_RAW:
        if values[2] > 31:
            raise RecordError(f'RAB_RAW.sender_id {values[2]} > 31')
        return RabRaw(values[0], values[1], values[2], tuple(values[3:11]))
    if frame.type == SALINITY:
        if not (0.0 <= values[2] <= 80.0):
            raise RecordError(f'SALINITY.salinity {values[2]} outside 0..80 ppt')
        return SalinitySample(*values)
    if frame.type == STATUS:
        return Status(*values)
    return Ack(*values)


def pump_state_byte(speed_code: int) -> int:
    """Map a pump speed code (0 fastest .. 4096 off) to OdourReading.pump_state (0 off..255)."""
    code = min(max(int(speed_code), 0), PUMP_OFF)
    return round((PUMP_OFF - code) * 255 / PUMP_OFF)


# ---- line-protocol (NMEA-style, PROTOCOLS.md section 3) equivalents -------------------------

def record_from_sentence(name: str, fields: list) -> Record:
    """Convert a parsed ``$WIND``/``$NTC``/``$VOC``/``$RAB``/``$SAL`` sentence into a record.

    Line records carry no board time; ``t_ms`` is 0. Raises :class:`RecordError`.
    """
    try:
        if name == 'WIND' and len(fields) == 3:
            sample = int(fields[0])
            angle_deg, loglik = float(fields[1]), float(fields[2])
            if not (0 <= sample <= 0xFFFF and 0.0 <= angle_deg < 360.0
                    and math.isfinite(loglik)):
                raise RecordError(f'WIND fields out of range: {fields}')
            return WindDir(0, sample, math.radians(angle_deg), loglik)
        if name == 'NTC' and len(fields) == 7:
            values = [int(f) for f in fields]
            _check_u16(values, 'NTC')
            return WindRaw(0, values[0], tuple(values[1:]))
        if name == 'VOC' and len(fields) in (4, 7):
            values = [int(f) for f in fields]
            _check_u16(values, 'VOC')
            pump = tuple(values[4:7]) if len(values) == 7 else (PUMP_OFF,) * 3
            if any(p > PUMP_OFF for p in pump):
                raise RecordError(f'VOC pump {pump} > {PUMP_OFF}')
            return OdourVoc(0, values[0], tuple(values[1:4]), pump)
        if name == 'RAB' and len(fields) == 10:
            values = [int(f) for f in fields]
            if not (0 <= values[0] <= 0xFFFF and 0 <= values[1] <= 31):
                raise RecordError(f'RAB sample/sender out of range: {values[:2]}')
            if any(not (-32768 <= v <= 32767) for v in values[2:]):
                raise RecordError('RAB rssi outside i16')
            return RabRaw(0, values[0], values[1], tuple(values[2:]))
        if name == 'SAL' and len(fields) == 4:
            sample = int(fields[0])
            salinity, temperature, conductivity = (float(f) for f in fields[1:])
            if not (0.0 <= salinity <= 80.0) or not (0 <= sample <= 0xFFFF):
                raise RecordError(f'SAL salinity {salinity} outside 0..80 ppt')
            return SalinitySample(0, sample, salinity, temperature, conductivity)
    except ValueError as error:
        if isinstance(error, RecordError):
            raise
        raise RecordError(f'{name}: non-numeric field ({error})') from None
    raise RecordError(f'unexpected sentence {name} with {len(fields)} fields')


def _check_u16(values: list, name: str) -> None:
    if any(not (0 <= v <= 0xFFFF) for v in values):
        raise RecordError(f'{name} field outside u16')
