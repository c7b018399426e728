"""DISAL boards on I2C presented as the byte stream of the serial bridge (PROTOCOLS.md §2).

The drivers decode one stream format. On a Khepera whose host talks I2C directly
(``/dev/i2c-3``), :class:`I2CBoardStream` polls the board's registers (Khepera III Toolbox
register maps, docs/sources.md#wind-board, #odour-board, #ir-board; multi-byte fields
little-endian, our assumption for the ARM host, docs/sources.md#i2c-access)
and returns the same COBS+CRC16 frames a serial bridge would send, so the node, the parser and
the diagnostics do not change. Host command frames written to it (CMD_PUMP) become register
writes.

- wind (0x52): register 0x90, 14 bytes: ``6 x u16 raw NTC, u16 sample_number`` -> WIND_RAW
  whenever ``sample_number`` changes;
- odour (0x50): 0x90, 8 bytes ``3 x u16 VOC, u16 sample_number`` plus 0x8c, 6 bytes pump
  speeds -> ODOR_VOC; CMD_PUMP -> write 0x8c ``u16 pump_id, u16 speed``;
- IR board (0x56): stream register 0x88, blocks of 18 bytes ``u8 status, u8 sender_id,
  8 x i16 RSSI``, at most 4 blocks per read, ``n = min(max(last_status, 1), 4)`` as the
  toolbox's ``i2c_stream``; status 255 = overrun (counted, stream reset by writing
  ``0x88, 1``), 0 or 254 = empty (the toolbox code and its wiki disagree,
  docs/sources.md#i2c-access; both accepted).
"""

from __future__ import annotations

import struct
from typing import Dict, Optional, Protocol, Tuple

from sensor_drivers.core.framing import FrameDecoder
from sensor_drivers.core.records import CMD_PUMP, OdourVoc, RabRaw, WindRaw, record_frame

ADDRESSES = {'wind': 0x52, 'odour': 0x50, 'ir': 0x56}
RAB_STREAM = 0x88
RAB_BLOCK = 18
RAB_MAX_BLOCKS = 4


class RegisterBus(Protocol):
    """Register access (``I2CTransport`` or a fake)."""

    def open(self) -> None:
        """Open the bus."""

    def close(self) -> None:
        """Close the bus."""

    def read_register(self, register: int, count: int) -> bytes:
        """Write ``register``, read ``count`` bytes."""

    def write_register(self, register: int, data: bytes = b'') -> None:
        """Write ``register`` then ``data``."""


class I2CBoardStream:
    """A board behind a :class:`RegisterBus`, read as a byte stream of binary frames.

    Parameters
    ----------
    bus : RegisterBus
        The device's register interface.
    device : str
        ``wind``, ``odour`` or ``ir``.
    poll_interval : float
        s, how long the reader should wait after a poll that found nothing new.
    """

    def __init__(self, bus: RegisterBus, device: str, poll_interval: float = 0.05) -> None:
        if device not in ADDRESSES:
            raise ValueError(f'device: I2C boards are {sorted(ADDRESSES)}, got {device!r}')
        self.bus = bus
        self.device = device
        self.poll_interval = float(poll_interval)
        self.last_sample: Optional[int] = None
        self.last_status = 1
        self.seq = 0
        self.commands = FrameDecoder()
        self.counters: Dict[str, int] = {'polls': 0, 'overruns': 0, 'empty': 0}

    def open(self) -> None:
        """Open the bus; reset the IR stream."""
        self.bus.open()
        self.last_sample = None
        if self.device == 'ir':
            self.bus.write_register(RAB_STREAM, b'\x01')

    def close(self) -> None:
        """Close the bus."""
        self.bus.close()

    def _frame(self, record) -> bytes:
        self.seq = (self.seq + 1) % 256
        return record_frame(record, self.seq)

    def read(self, max_bytes: int = 4096) -> bytes:
        """Poll the registers once; return frames for new samples (b'' if none)."""
        self.counters['polls'] += 1
        if self.device == 'wind':
            values = struct.unpack('<7H', self.bus.read_register(0x90, 14))
            if values[6] == self.last_sample:
                return b''
            self.last_sample = values[6]
            return self._frame(WindRaw(0, values[6], tuple(values[:6])))
        if self.device == 'odour':
            voc = struct.unpack('<4H', self.bus.read_register(0x90, 8))
            if voc[3] == self.last_sample:
                return b''
            self.last_sample = voc[3]
            pump = struct.unpack('<3H', self.bus.read_register(0x8C, 6))
            pump = tuple(min(p, 4096) for p in pump)
            return self._frame(OdourVoc(0, voc[3], tuple(voc[:3]), pump))
        return self._read_rab()

    def _read_rab(self) -> bytes:
        count = min(max(self.last_status, 1), RAB_MAX_BLOCKS)
        data = self.bus.read_register(RAB_STREAM, RAB_BLOCK * count)
        out = b''
        for k in range(count):
            block = data[k * RAB_BLOCK:(k + 1) * RAB_BLOCK]
            status = block[0]
            self.last_status = status
            if status == 255:
                self.counters['overruns'] += 1
                self.bus.write_register(RAB_STREAM, b'\x01')
                self.last_status = 1
                break
            if status in (0, 254):
                self.counters['empty'] += 1
                self.last_status = 1
                break
            sender = block[1]
            rssi = struct.unpack('<8h', block[2:])
            if sender > 31:
                continue  # an invalid id switches the emitter off: not a real block
            self.last_sample = ((self.last_sample or 0) + 1) % 65536
            out += self._frame(RabRaw(0, self.last_sample, sender, rssi))
        return out

    def write(self, data: bytes) -> None:
        """Translate host command frames into register writes (CMD_PUMP; others ignored)."""
        for frame in self.commands.feed(data):
            if frame.type == CMD_PUMP and len(frame.payload) == 4 and self.device == 'odour':
                self.bus.write_register(0x8C, frame.payload)


def parse_i2c_url(url: str) -> Tuple[str, Optional[int]]:
    """Parse ``i2c:///dev/i2c-3[?address=0x50]``; return ``(bus_path, address or None)``."""
    if not url.startswith('i2c://'):
        raise ValueError(f'port: {url!r} is not an i2c:// URL')
    rest = url[len('i2c://'):]
    path, _, query = rest.partition('?')
    address = None
    for item in filter(None, query.split('&')):
        key, _, value = item.partition('=')
        if key != 'address':
            raise ValueError(f'port: unknown i2c URL option {key!r} (only address=)')
        try:
            address = int(value, 0)
        except ValueError:
            raise ValueError(f'port: i2c address {value!r} is not an integer') from None
    if not path.startswith('/dev/'):
        raise ValueError(f'port: i2c bus path {path!r} must be /dev/i2c-N')
    return path, address
