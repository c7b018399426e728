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

:class:`ReceiveQueue` is the bounded hand-over of received chunks from a reader thread to
the executor (oldest dropped and counted, taken in byte-budgeted slices).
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
        self._select = False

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
        # a socket's in_waiting only says "readable or not": open it non-blocking and wait
        # on its descriptor here, so one read takes everything the kernel holds
        self._select = self.url.startswith('socket://')
        if self._select:
            kwargs['timeout'] = 0
        try:
            if self._select:
                # pyserial flushes a socket on open by reading until it is empty, which
                # never ends while the far end streams faster than that loop: skip it (the
                # parsers discard a partial first frame anyway)
                handle = serial.serial_for_url(self.url, do_not_open=True, **kwargs)
                handle.reset_input_buffer = lambda: None
                handle.open()
                self.handle = handle
            else:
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

    def read(self, max_bytes: int = 65536) -> bytes:
        """Read everything available, up to ``max_bytes`` (waits at most ``timeout``).

        Device files, ptys, ``loop://`` and ``rfc2217://`` report the buffered count in
        ``in_waiting``; a ``socket://`` port (opened non-blocking) waits on its descriptor and
        then takes all the kernel holds in one non-blocking read.
        """
        import select

        import serial
        if self.handle is None:
            raise TransportError(f'{self.url} is not open')
        try:
            if self._select:
                ready, _, _ = select.select([self.handle.fileno()], [], [], self.timeout)
                return self.handle.read(max_bytes) if ready else b''
            waiting = self.handle.in_waiting
            return self.handle.read(min(max(waiting, 1), max_bytes))
        except (serial.SerialException, OSError, TypeError, AttributeError,
                ValueError) as error:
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

    def read(self, now: float, max_bytes: int = 65536) -> bytes:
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


class ReceiveQueue:
    """Bounded, thread-safe queue of received chunks ``(t, bytes)``: the oldest bytes go first.

    The reader thread :meth:`put` s what the device delivered with its receive time; the
    executor :meth:`take` s at most a byte budget per poll, so a flood neither grows memory
    without bound nor holds the executor (timers and diagnostics keep their period). When
    more than ``max_bytes`` are waiting, whole chunks are dropped from the old end (a partial
    frame at the cut is then rejected and counted by the parser, which resynchronises).

    Parameters
    ----------
    max_bytes : int
        Bytes kept at most (>= 1).

    Attributes
    ----------
    dropped_bytes, dropped_chunks : int
        What overflow discarded (reported as ``rx_dropped_bytes`` / ``rx_dropped_chunks``).
    peak_bytes : int
        Largest fill seen.
    """

    def __init__(self, max_bytes: int = 1 << 20) -> None:
        import collections
        import threading
        if int(max_bytes) < 1:
            raise ValueError(f'rx_queue_bytes: must be >= 1, got {max_bytes}')
        self.max_bytes = int(max_bytes)
        self._chunks: 'collections.deque' = collections.deque()
        self._lock = threading.Lock()
        self._bytes = 0
        self.dropped_bytes = 0
        self.dropped_chunks = 0
        self.peak_bytes = 0

    def put(self, t: float, data: bytes) -> None:
        """Append one chunk received at ``t``; drop the oldest chunks beyond the bound."""
        if not data:
            return
        cut = max(len(data) - self.max_bytes, 0)
        data = bytes(data[cut:])
        with self._lock:
            if cut:                      # the head of a chunk larger than the whole bound
                self.dropped_bytes += cut
                self.dropped_chunks += 1
            self._chunks.append((t, data))
            self._bytes += len(data)
            while self._bytes > self.max_bytes:
                _, old = self._chunks.popleft()
                self._bytes -= len(old)
                self.dropped_bytes += len(old)
                self.dropped_chunks += 1
            self.peak_bytes = max(self.peak_bytes, self._bytes)

    def take(self, budget: int) -> list:
        """Remove and return up to ``budget`` bytes as ``[(t, bytes), ...]`` in arrival order.

        A chunk larger than what is left of the budget is split; its rest keeps its time.
        """
        out = []
        with self._lock:
            while self._chunks and budget > 0:
                t, data = self._chunks[0]
                if len(data) <= budget:
                    self._chunks.popleft()
                else:
                    self._chunks[0] = (t, data[budget:])
                    data = data[:budget]
                out.append((t, data))
                self._bytes -= len(data)
                budget -= len(data)
        return out

    def clear(self) -> None:
        """Drop everything waiting (not counted as overflow)."""
        with self._lock:
            self._chunks.clear()
            self._bytes = 0

    def __len__(self) -> int:
        """Bytes waiting."""
        return self._bytes

    @property
    def counters(self) -> Dict[str, int]:
        """Overflow counters and the queue's fill, for diagnostics."""
        return {'rx_dropped_bytes': self.dropped_bytes, 'rx_dropped_chunks': self.dropped_chunks,
                'rx_queued_bytes': self._bytes, 'rx_peak_queued_bytes': self.peak_bytes}
