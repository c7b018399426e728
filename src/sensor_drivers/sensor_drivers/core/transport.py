"""Byte transports (pyserial URL, Linux i2c-dev) and a reconnecting link with back-off.

No ROS here and no clock of its own: :class:`ReconnectingLink` is told the current time
(s, any monotonic origin) by its caller, so its back-off schedule is unit-testable.

Transports
----------
- :class:`SerialTransport`: anything ``serial.serial_for_url`` opens: ``/dev/ttyUSB0``,
  ``/dev/serial/by-id/...``, a pty slave ``/dev/pts/N``, ``loop://``, ``socket://host:port``,
  ``spy://...`` (logging tap). Real device paths are opened with ``exclusive=True`` so a
  second reader cannot silently split the stream.
- :class:`I2CTransport`: a register device on ``/dev/i2c-N`` (ioctl ``I2C_SLAVE``), with
  ``read_register`` / ``write_register`` as the DISAL boards' i2cal module does (write the
  1-byte register, then read a fixed count).
"""

from __future__ import annotations

import os
from typing import Callable, Dict, Optional, Protocol


class TransportError(IOError):
    """The device could not be opened, or disappeared during a read or write."""


class ByteTransport(Protocol):
    """What a stream driver needs from a transport."""

    def open(self) -> None:
        """Open the device; raise :class:`TransportError` on failure."""

    def close(self) -> None:
        """Close the device (idempotent)."""

    def read(self, max_bytes: int) -> bytes:
        """Return up to ``max_bytes`` available bytes (b'' on timeout)."""

    def write(self, data: bytes) -> None:
        """Write all of ``data``; raise :class:`TransportError` on failure."""


class SerialTransport:
    """pyserial transport opened from a URL or device path.

    Parameters
    ----------
    url : str
        Device path or pyserial URL.
    baudrate : int
        Bit/s (ignored by ``loop://`` and ptys, honoured by real UARTs).
    timeout : float
        s, read timeout (keep short so the reader thread notices shutdown).
    write_timeout : float
        s, write timeout (a stuck write raises instead of blocking forever).
    """

    def __init__(self, url: str, baudrate: int = 115200, timeout: float = 0.05,
                 write_timeout: float = 0.5) -> None:
        if not url:
            raise ValueError('port: empty device path / URL')
        if baudrate <= 0:
            raise ValueError(f'baud_rate: must be > 0, got {baudrate}')
        self.url = url
        self.baudrate = int(baudrate)
        self.timeout = float(timeout)
        self.write_timeout = float(write_timeout)
        self.handle = None

    @property
    def is_open(self) -> bool:
        """True while the port is open."""
        return self.handle is not None

    def open(self) -> None:
        """Open the port; raise :class:`TransportError` if it cannot be opened."""
        import serial
        kwargs = dict(baudrate=self.baudrate, timeout=self.timeout,
                      write_timeout=self.write_timeout)
        if '://' not in self.url:
            kwargs['exclusive'] = True
        try:
            self.handle = serial.serial_for_url(self.url, **kwargs)
        except (serial.SerialException, OSError, ValueError) as error:
            self.handle = None
            raise TransportError(f'cannot open {self.url}: {error}') from error

    def close(self) -> None:
        """Close the port (idempotent)."""
        if self.handle is not None:
            try:
                self.handle.close()
            except Exception:  # noqa: BLE001 - closing a vanished device may fail any way
                pass
            self.handle = None

    def read(self, max_bytes: int = 4096) -> bytes:
        """Read what is available (waits at most ``timeout``)."""
        import serial
        if self.handle is None:
            raise TransportError(f'{self.url} is not open')
        try:
            waiting = self.handle.in_waiting
            return self.handle.read(min(max(waiting, 1), max_bytes))
        except (serial.SerialException, OSError, TypeError, AttributeError) as error:
            raise TransportError(f'read from {self.url} failed: {error}') from error

    def write(self, data: bytes) -> None:
        """Write ``data``; raise :class:`TransportError` on failure or timeout."""
        import serial
        if self.handle is None:
            raise TransportError(f'{self.url} is not open')
        try:
            self.handle.write(bytes(data))
            self.handle.flush()
        except (serial.SerialException, serial.SerialTimeoutException, OSError) as error:
            raise TransportError(f'write to {self.url} failed: {error}') from error


I2C_SLAVE = 0x0703  # linux/i2c-dev.h


class I2CTransport:
    """Register access to an I2C device through Linux ``/dev/i2c-N``.

    Parameters
    ----------
    bus_path : str
        e.g. ``/dev/i2c-3`` (the Khepera's add-on bus).
    address : int
        7-bit device address (0x52 wind, 0x50 odour, 0x56 IR board).
    """

    def __init__(self, bus_path: str, address: int) -> None:
        if not (0x03 <= address <= 0x77):
            raise ValueError(f'i2c_address: 0x{address:02X} outside 0x03..0x77')
        self.bus_path = bus_path
        self.address = int(address)
        self.fd: Optional[int] = None

    def open(self) -> None:
        """Open the bus and select the device."""
        import fcntl
        try:
            self.fd = os.open(self.bus_path, os.O_RDWR)
            fcntl.ioctl(self.fd, I2C_SLAVE, self.address)
        except OSError as error:
            self.close()
            raise TransportError(f'cannot open {self.bus_path}@0x{self.address:02X}: '
                                 f'{error}') from error

    def close(self) -> None:
        """Close the bus (idempotent)."""
        if self.fd is not None:
            try:
                os.close(self.fd)
            except OSError:
                pass
            self.fd = None

    def read_register(self, register: int, count: int) -> bytes:
        """Write the register byte, then read ``count`` bytes."""
        if self.fd is None:
            raise TransportError(f'{self.bus_path} is not open')
        try:
            os.write(self.fd, bytes([register]))
            data = os.read(self.fd, count)
        except OSError as error:
            raise TransportError(f'i2c read 0x{register:02X} failed: {error}') from error
        if len(data) != count:
            raise TransportError(f'i2c read 0x{register:02X}: {len(data)} of {count} bytes')
        return data

    def write_register(self, register: int, data: bytes = b'') -> None:
        """Write the register byte followed by ``data``."""
        if self.fd is None:
            raise TransportError(f'{self.bus_path} is not open')
        try:
            os.write(self.fd, bytes([register]) + bytes(data))
        except OSError as error:
            raise TransportError(f'i2c write 0x{register:02X} failed: {error}') from error


class ReconnectingLink:
    """Open/read/write a transport, reopening it with exponential back-off when it fails.

    Parameters
    ----------
    transport : ByteTransport
        The device.
    backoff_min, backoff_max : float
        s, first and largest wait between reopen attempts (doubling in between).
    on_connect : callable, optional
        Called after every successful open (e.g. re-send the stream configuration); a
        :class:`TransportError` it raises counts as a failed connection.
    """

    def __init__(self, transport: ByteTransport, backoff_min: float = 0.5,
                 backoff_max: float = 5.0,
                 on_connect: Optional[Callable[['ReconnectingLink'], None]] = None) -> None:
        if not (0.0 < backoff_min <= backoff_max):
            raise ValueError(f'reconnect_backoff: need 0 < min <= max, got {backoff_min}, '
                             f'{backoff_max}')
        self.transport = transport
        self.backoff_min = float(backoff_min)
        self.backoff_max = float(backoff_max)
        self.on_connect = on_connect
        self.connected = False
        self.next_attempt = -float('inf')
        self.backoff = self.backoff_min
        self.last_error = ''
        self.counters: Dict[str, int] = {'connects': 0, 'disconnects': 0, 'open_failures': 0,
                                         'bytes_in': 0, 'bytes_out': 0}

    def _fail(self, now: float, error: Exception, was_connected: bool) -> None:
        self.transport.close()
        self.connected = False
        self.last_error = str(error)
        if was_connected:
            self.counters['disconnects'] += 1
            self.backoff = self.backoff_min
        else:
            self.counters['open_failures'] += 1
        self.next_attempt = now + self.backoff
        self.backoff = min(2.0 * self.backoff, self.backoff_max)

    def ensure_open(self, now: float) -> bool:
        """Try to open if disconnected and the back-off has elapsed; return ``connected``."""
        if self.connected:
            return True
        if now < self.next_attempt:
            return False
        try:
            self.transport.open()
            self.connected = True
            if self.on_connect is not None:
                self.on_connect(self)
        except TransportError as error:
            self._fail(now, error, was_connected=False)
            return False
        self.counters['connects'] += 1
        self.backoff = self.backoff_min
        self.last_error = ''
        return True

    def read(self, now: float, max_bytes: int = 4096) -> bytes:
        """Return available bytes, or b'' while disconnected (reconnecting when due)."""
        if not self.ensure_open(now):
            return b''
        try:
            data = self.transport.read(max_bytes)
        except TransportError as error:
            self._fail(now, error, was_connected=True)
            return b''
        self.counters['bytes_in'] += len(data)
        return data

    def write(self, now: float, data: bytes) -> bool:
        """Write ``data``; return False (and schedule a reconnect) if it could not be sent."""
        if not self.ensure_open(now):
            return False
        try:
            self.transport.write(data)
        except TransportError as error:
            self._fail(now, error, was_connected=True)
            return False
        self.counters['bytes_out'] += len(data)
        return True

    def seconds_until_retry(self, now: float) -> float:
        """Return the seconds until the next reopen attempt (0 when connected or due)."""
        return 0.0 if self.connected else max(self.next_attempt - now, 0.0)

    def close(self) -> None:
        """Close the transport and stay closed until the next ``ensure_open``."""
        self.transport.close()
        self.connected = False
