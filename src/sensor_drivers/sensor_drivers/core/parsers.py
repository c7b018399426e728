"""Per-device stream parsers: bytes in, records out, every bad frame counted.

A :class:`DeviceParser` wraps one framing decoder (binary COBS+CRC16 or NMEA lines) and the
record decoder, and only accepts the record types of its device. The GPS/compass parser reads
standard NMEA 0183 (GGA, RMC, HDT, HDG) with the checksum made mandatory.

Plausibility: a record that frames and decodes but carries a value no device can report is
rejected and counted as ``implausible`` and ``implausible_<reason>`` (reported on
``/diagnostics`` as ``parser_implausible_<reason>``), with the limits of :data:`LIMITS`:
GPS latitude/longitude finite within +-90/+-180 deg, altitude within ``gps_altitude`` m,
HDOP within ``gps_hdop``, satellites 0..``gps_satellites``, fix quality 0..8; salinity probe
temperature and conductivity finite within their ranges. Text fields spelling ``nan`` or
``inf`` are rejected, never passed on; an *absent* optional field (empty in the sentence) is
NaN by the NavSatFix convention (unknown).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Tuple, Union

from plume_common.guards import finite, in_range

from sensor_drivers.core.framing import FrameDecoder, LineDecoder
from sensor_drivers.core.records import (Ack, OdourVoc, RabRaw, Record, RecordError,
                                         SalinitySample, Status, WindDir, WindRaw,
                                         decode_record, record_from_sentence)

PROTOCOLS = ('binary', 'nmea')

LIMITS = {
    'gps_altitude': (-1000.0, 50000.0),     # m above the geoid
    'gps_hdop': (0.0, 99.99),               # NMEA's largest
    'gps_satellites': 99,
    'gps_quality': 8,
    'salinity_temperature': (-5.0, 60.0),   # degC
    'salinity_conductivity': (0.0, 30.0),   # S/m
}
"""Plausible ranges of the decoded fields (closed intervals)."""


class Implausible(RecordError):
    """A decoded field outside what the device can report; ``reason`` names it."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason


def _check(reason: str, value: float, bounds: Tuple[float, float]) -> float:
    if not in_range(value, *bounds):
        raise Implausible(reason, f'{reason} {value!r} outside {bounds}')
    return float(value)


def record_problem(record: Record) -> Optional[str]:
    """The plausibility reason a decoded device record fails, or ``None``."""
    if isinstance(record, SalinitySample):
        if not in_range(record.temperature, *LIMITS['salinity_temperature']):
            return 'salinity_temperature'
        if not in_range(record.conductivity, *LIMITS['salinity_conductivity']):
            return 'salinity_conductivity'
        if not finite(record.salinity):
            return 'salinity_value'
    elif isinstance(record, WindDir):
        if not finite(record.angle, record.log_likelihood):
            return 'wind_not_finite'
    return None


def count_implausible(counters: Dict[str, int], reason: str) -> None:
    """Count one implausible record in ``counters`` (total and by reason)."""
    counters['implausible'] = counters.get('implausible', 0) + 1
    key = f'implausible_{reason}'
    counters[key] = counters.get(key, 0) + 1


DEVICE_RECORDS = {
    'wind': (WindRaw, WindDir),
    'odour': (OdourVoc,),
    'ir': (RabRaw,),
    'salinity': (SalinitySample,),
}


class DeviceParser:
    """Stream parser for one board.

    Parameters
    ----------
    device : str
        One of ``wind``, ``odour``, ``ir``, ``salinity``.
    protocol : str
        ``binary`` (COBS + CRC-16 frames) or ``nmea`` (checksummed lines).

    Attributes
    ----------
    counters : dict
        Framing counters plus ``payload`` (CRC-valid frame with a bad payload) and
        ``unexpected`` (valid record of another device). ``records_ok`` counts accepted
        records; ``status`` holds the last heartbeat.
    """

    def __init__(self, device: str, protocol: str = 'binary') -> None:
        if device not in DEVICE_RECORDS:
            raise ValueError(f'device: must be one of {sorted(DEVICE_RECORDS)}, got {device!r}')
        if protocol not in PROTOCOLS:
            raise ValueError(f'protocol: must be one of {PROTOCOLS}, got {protocol!r}')
        self.device = device
        self.protocol = protocol
        self.accepted = DEVICE_RECORDS[device]
        self.decoder: Union[FrameDecoder, LineDecoder] = (
            FrameDecoder() if protocol == 'binary' else LineDecoder())
        self.extra = {'records_ok': 0, 'payload': 0, 'unexpected': 0, 'implausible': 0}
        self.status: Optional[Status] = None

    @property
    def counters(self) -> Dict[str, int]:
        """All counters, framing and record level."""
        merged = dict(self.decoder.counters)
        merged.update(self.extra)
        return merged

    @property
    def bad_frames(self) -> int:
        """Every rejected frame or line, whatever the reason."""
        return (self.decoder.bad_frames + self.extra['payload'] + self.extra['unexpected'] +
                self.extra['implausible'])

    def reset_stream(self) -> None:
        """Drop partial input (after a reconnect)."""
        self.decoder.reset_stream()

    def feed(self, data: bytes) -> List[Record]:
        """Consume raw bytes; return the accepted records in arrival order."""
        records: List[Record] = []
        if self.protocol == 'binary':
            for frame in self.decoder.feed(data):
                try:
                    record = decode_record(frame)
                except RecordError:
                    self.extra['payload'] += 1
                    continue
                self._accept(record, records)
        else:
            for name, fields in self.decoder.feed(data):
                try:
                    record = record_from_sentence(name, fields)
                except RecordError:
                    self.extra['payload'] += 1
                    continue
                self._accept(record, records)
        return records

    def _accept(self, record: Record, records: List[Record]) -> None:
        if isinstance(record, Status):
            self.status = record
            self.extra['records_ok'] += 1
        elif isinstance(record, Ack):
            self.extra['records_ok'] += 1
        elif isinstance(record, self.accepted):
            reason = record_problem(record)
            if reason is not None:
                count_implausible(self.extra, reason)
                return
            self.extra['records_ok'] += 1
            records.append(record)
        else:
            self.extra['unexpected'] += 1


# ---- NMEA 0183 GPS and compass ---------------------------------------------------------------

@dataclass(frozen=True)
class GpsFix:
    """Position fix: degrees, metres; ``quality`` 0 = no fix (GGA) or 'V' (RMC)."""

    latitude: float
    longitude: float
    altitude: float
    quality: int
    satellites: int
    hdop: float


@dataclass(frozen=True)
class Heading:
    """True heading from a compass sentence, degrees clockwise from north."""

    heading_deg: float


def _nmea_coordinate(value: str, hemisphere: str, degree_digits: int) -> float:
    if len(value) < degree_digits + 2:
        raise RecordError(f'coordinate {value!r} too short')
    degrees = int(value[:degree_digits])
    minutes = float(value[degree_digits:])
    if not (0.0 <= minutes < 60.0) or degrees < 0:
        raise Implausible('gps_coordinate', f'coordinate {value!r} outside the format')
    result = degrees + minutes / 60.0
    if hemisphere in ('S', 'W'):
        result = -result
    elif hemisphere not in ('N', 'E'):
        raise RecordError(f'hemisphere {hemisphere!r}')
    limit = 90.0 if degree_digits == 2 else 180.0
    if not abs(result) <= limit:
        raise Implausible('gps_coordinate', f'coordinate {result} beyond {limit}')
    return result


def format_nmea_coordinate(value: float, is_latitude: bool) -> Tuple[str, str]:
    """Return the NMEA ``ddmm.mmmmm`` / ``dddmm.mmmmm`` text and hemisphere of a coordinate."""
    hemisphere = ('N' if value >= 0 else 'S') if is_latitude else ('E' if value >= 0 else 'W')
    value = abs(value)
    degrees = int(value)
    minutes = (value - degrees) * 60.0
    if minutes >= 59.9999995:
        degrees, minutes = degrees + 1, 0.0
    width = 2 if is_latitude else 3
    return f'{degrees:0{width}d}{minutes:09.6f}', hemisphere


class GpsCompassParser:
    """NMEA 0183 parser for GPS (GGA, RMC) and compass (HDT, HDG) sentences.

    Any talker id is accepted (``GP``, ``GN``, ``HE``, ``HC`` ...). Other sentence types are
    counted in ``ignored`` (valid but unused, not bad).
    """

    def __init__(self) -> None:
        self.decoder = LineDecoder()
        self.extra = {'records_ok': 0, 'payload': 0, 'ignored': 0, 'implausible': 0}

    @property
    def counters(self) -> Dict[str, int]:
        """All counters."""
        merged = dict(self.decoder.counters)
        merged.update(self.extra)
        return merged

    @property
    def bad_frames(self) -> int:
        """Every rejected sentence."""
        return self.decoder.bad_frames + self.extra['payload'] + self.extra['implausible']

    def reset_stream(self) -> None:
        """Drop partial input (after a reconnect)."""
        self.decoder.reset_stream()

    def feed(self, data: bytes) -> List[Union[GpsFix, Heading]]:
        """Consume raw bytes; return fixes and headings in arrival order."""
        out: List[Union[GpsFix, Heading]] = []
        for name, fields in self.decoder.feed(data):
            try:
                item = self._decode(name, fields)
            except Implausible as error:
                count_implausible(self.extra, error.reason)
                continue
            except (RecordError, ValueError, IndexError, OverflowError):
                self.extra['payload'] += 1
                continue
            if item is None:
                self.extra['ignored'] += 1
            else:
                self.extra['records_ok'] += 1
                out.append(item)
        return out

    @staticmethod
    def _decode(name: str, fields: List[str]) -> Optional[Union[GpsFix, Heading]]:
        kind = name[-3:] if len(name) == 5 else ''
        if kind == 'GGA':
            if len(fields) < 9:
                raise RecordError('GGA: too few fields')
            quality = int(fields[5]) if fields[5] else 0
            if not 0 <= quality <= LIMITS['gps_quality']:
                raise Implausible('gps_quality', f'GGA: fix quality {quality}')
            if quality == 0 or not fields[1]:
                return GpsFix(math.nan, math.nan, math.nan, 0, 0, math.nan)
            satellites = int(fields[6] or 0)
            if not 0 <= satellites <= LIMITS['gps_satellites']:
                raise Implausible('gps_satellites', f'GGA: {satellites} satellites')
            altitude = (_check('gps_altitude', float(fields[8]), LIMITS['gps_altitude'])
                        if fields[8] else math.nan)
            hdop = (_check('gps_hdop', float(fields[7]), LIMITS['gps_hdop'])
                    if fields[7] else math.nan)
            return GpsFix(_nmea_coordinate(fields[1], fields[2], 2),
                          _nmea_coordinate(fields[3], fields[4], 3), altitude, quality,
                          satellites, hdop)
        if kind == 'RMC':
            if len(fields) < 8:
                raise RecordError('RMC: too few fields')
            if fields[1] != 'A':
                return GpsFix(math.nan, math.nan, math.nan, 0, 0, math.nan)
            return GpsFix(_nmea_coordinate(fields[2], fields[3], 2),
                          _nmea_coordinate(fields[4], fields[5], 3), math.nan, 1, 0, math.nan)
        if kind in ('HDT', 'HDG'):
            if not fields or not fields[0]:
                raise RecordError(f'{kind}: empty heading')
            heading = float(fields[0])
            if kind == 'HDG' and len(fields) >= 4 and fields[3]:
                # HDG: magnetic sensor heading + deviation (fields 1, 2) + variation (3, 4)
                if fields[1]:
                    heading += float(fields[1]) * (1 if fields[2] == 'E' else -1)
                heading += float(fields[3]) * (1 if fields[4] == 'E' else -1)
            if not math.isfinite(heading) or not (-360.0 <= heading <= 720.0):
                raise Implausible('heading', f'{kind}: heading {heading}')
            return Heading(heading % 360.0)
        return None


def feed_all(parser: Union[DeviceParser, GpsCompassParser], chunks: Iterable[bytes]) -> list:
    """Feed every chunk to ``parser``; return all outputs (test and tool convenience)."""
    out: list = []
    for chunk in chunks:
        out.extend(parser.feed(chunk))
    return out
