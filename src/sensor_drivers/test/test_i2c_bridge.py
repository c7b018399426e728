"""I2C register polling presented as the serial bridge's frames (fake register bus)."""

import struct

import pytest

from sensor_drivers.core.i2c_bridge import I2CBoardStream, parse_i2c_url
from sensor_drivers.core.parsers import DeviceParser
from sensor_drivers.core.records import OdourVoc, RabRaw, WindRaw, pump_command
from sensor_drivers.core.transport import I2CTransport, ReconnectingLink, TransportError


class FakeBus:
    """Register file of a DISAL board; ``gone`` makes every access fail like EIO."""

    def __init__(self):
        self.registers = {}
        self.stream = []
        self.writes = []
        self.gone = False

    def open(self):
        if self.gone:
            raise TransportError('no device')

    def close(self):
        pass

    def read_register(self, register, count):
        if self.gone:
            raise TransportError('EIO')
        if register == 0x88:
            out = b''
            for _ in range(count // 18):
                out += self.stream.pop(0) if self.stream else bytes(18)
            return out
        return self.registers[register][:count]

    def write_register(self, register, data=b''):
        if self.gone:
            raise TransportError('EIO')
        self.writes.append((register, bytes(data)))


def test_wind_registers_become_wind_raw_records():
    bus = FakeBus()
    bus.registers[0x90] = struct.pack('<7H', 31012, 30877, 30550, 30901, 31200, 31044, 12)
    stream = I2CBoardStream(bus, 'wind')
    parser = DeviceParser('wind', 'binary')
    stream.open()
    assert parser.feed(stream.read()) == [WindRaw(0, 12, (31012, 30877, 30550, 30901, 31200,
                                                          31044))]
    assert stream.read() == b''  # same sample number: nothing new
    bus.registers[0x90] = struct.pack('<7H', 1, 2, 3, 4, 5, 6, 13)
    assert parser.feed(stream.read())[0].sample == 13


def test_odour_registers_and_pump_command():
    bus = FakeBus()
    bus.registers[0x90] = struct.pack('<4H', 18234, 7, 9, 57)
    bus.registers[0x8C] = struct.pack('<3H', 4096, 0, 4096)
    stream = I2CBoardStream(bus, 'odour')
    stream.open()
    records = DeviceParser('odour', 'binary').feed(stream.read())
    assert records == [OdourVoc(0, 57, (18234, 7, 9), (4096, 0, 4096))]
    stream.write(pump_command(3, 1, 2048))
    assert bus.writes == [(0x8C, struct.pack('<HH', 1, 2048))]


def test_ir_stream_blocks_overrun_and_empty():
    bus = FakeBus()
    block = lambda status, sender, rssi: struct.pack('<BB8h', status, sender, *rssi)  # noqa
    rssi = (812, 4410, 9120, 3980, 601, 120, 40, 77)
    bus.stream = [block(3, 2, rssi)]                    # "3 more blocks available"
    stream = I2CBoardStream(bus, 'ir')
    stream.open()
    assert bus.writes == [(0x88, b'\x01')]              # stream reset on open
    parser = DeviceParser('ir', 'binary')
    assert parser.feed(stream.read()) == [RabRaw(0, 1, 2, rssi)]
    bus.stream = [block(2, 4, rssi), block(1, 5, rssi), block(0, 0, (0,) * 8)]
    out = parser.feed(stream.read())                    # reads min(3, 4) blocks
    assert [r.sender_id for r in out] == [4, 5] and stream.counters['empty'] == 1
    bus.stream = [block(255, 0, (0,) * 8)]
    assert stream.read() == b'' and stream.counters['overruns'] == 1
    assert bus.writes[-1] == (0x88, b'\x01')


def test_i2c_disappearing_device_reconnects():
    bus = FakeBus()
    bus.registers[0x90] = struct.pack('<7H', 1, 2, 3, 4, 5, 6, 1)
    link = ReconnectingLink(I2CBoardStream(bus, 'wind'), backoff_min=0.5, backoff_max=1.0)
    assert link.read(0.0)
    bus.gone = True
    assert link.read(0.1) == b'' and link.counters['disconnects'] == 1
    bus.gone = False
    bus.registers[0x90] = struct.pack('<7H', 1, 2, 3, 4, 5, 6, 2)
    assert link.read(0.2) == b''     # back-off not over
    assert link.read(0.7) and link.counters['connects'] == 2


def test_i2c_url_and_errors():
    assert parse_i2c_url('i2c:///dev/i2c-3') == ('/dev/i2c-3', None)
    assert parse_i2c_url('i2c:///dev/i2c-3?address=0x56') == ('/dev/i2c-3', 0x56)
    with pytest.raises(ValueError, match='address'):
        parse_i2c_url('i2c:///dev/i2c-3?address=zz')
    with pytest.raises(ValueError, match='option'):
        parse_i2c_url('i2c:///dev/i2c-3?speed=1')
    with pytest.raises(ValueError, match='i2c_address'):
        I2CTransport('/dev/i2c-3', 0x90)
    with pytest.raises(TransportError, match='/dev/i2c-99'):
        I2CTransport('/dev/i2c-99', 0x52).open()
    with pytest.raises(ValueError, match='device'):
        I2CBoardStream(FakeBus(), 'modem')
