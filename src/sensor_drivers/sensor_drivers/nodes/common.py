"""Shared node plumbing of the drivers: /diagnostics helper, the serial driver base.

The QoS profiles, stamp conversions, ``yaw_from_quaternion`` and ``run_node`` live in
:mod:`plume_common`; they are re-exported here under their historical names
(``stamp_to_sec`` = :func:`plume_common.stamps.seconds`, ``sec_to_stamp`` =
:func:`plume_common.stamps.to_time_msg`) for the driver nodes that import them from here.

:class:`Diagnostics` and :class:`RateMeter` live in :mod:`plume_common.diagnostics` (every
node reports there) and are re-exported here.

:class:`SerialDriverNode` is the base of every ``serial_*_node``: it declares the transport
parameters, runs one reader thread that owns the device (reconnecting with back-off when it
disappears), hands received bytes to the executor through a queue, and reports connection
state and frame counters on ``/diagnostics``. The thread stops in :meth:`close` /
:meth:`destroy_node`.

Flood and staleness rules: the hand-over is a bounded
:class:`sensor_drivers.core.transport.ReceiveQueue` (``rx_queue_bytes``; the oldest bytes
are dropped and counted, WARN in the period they are), drained ``poll_byte_budget`` bytes per
poll so the node's timers and ``/diagnostics`` keep their period whatever the device sends.
Every chunk carries the node-clock time (sim time under ``use_sim_time``) read by the reader
thread when it arrived; records are stamped with it, and staleness and rates are judged in
the node clock. Input rejects (a message on a driver's input topic that fails its checks,
or a callback that raised) are counted by reason in :attr:`SerialDriverNode.rejects`.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from typing import Any, Callable, Dict, Optional, Tuple

from plume_common.angles import yaw_from_quaternion  # noqa: F401 (re-exported)
from plume_common.diagnostics import (ERROR, OK, STALE, WARN,  # noqa: F401 (re-exported)
                                      Diagnostics, RateMeter, guarded, reject_task)
from plume_common.guards import RejectCounter
from plume_common.node_main import run_node  # noqa: F401 (re-exported)
from plume_common.qos import (ACOUSTIC_QOS, LATCHED_QOS, RELIABLE_QOS,  # noqa: F401
                              SENSOR_QOS, SNAPSHOT_QOS)
from plume_common.stamps import seconds as stamp_to_sec  # noqa: F401 (re-exported)
from plume_common.stamps import to_time_msg as sec_to_stamp  # noqa: F401 (re-exported)
from rclpy.node import Node

from sensor_drivers.core.i2c_bridge import ADDRESSES, I2CBoardStream, parse_i2c_url
from sensor_drivers.core.parameters import serial_driver_parameters
from sensor_drivers.core.transport import (I2CTransport, ReceiveQueue, ReconnectingLink,
                                           SerialTransport)

READ_CHUNK = 65536
"""Bytes the reader thread asks the transport for per read."""
DRAIN_SLICE = 512
"""Bytes handed to the parser at a time; the poll's work limit is checked between slices."""


def robot_id_of(node: Node) -> str:
    """The ``robot_id`` parameter, or the node's namespace without slashes."""
    value = node.get_parameter('robot_id').value
    return value or node.get_namespace().strip('/').split('/')[-1]


class SerialDriverNode(Node):
    """Base of the serial hardware drivers (not instantiated by itself).

    Parameters declared here: ``robot_id`` (str), ``port`` (str, device, pyserial URL, or
    ``i2c:///dev/i2c-N[?address=0xNN]`` for the boards with an I2C interface),
    ``baud_rate`` (int), ``reconnect_backoff_min`` / ``reconnect_backoff_max`` (s),
    ``diagnostic_period`` (s), ``poll_period`` (s, how often received bytes are processed),
    ``stale_timeout`` (s in the node clock, no valid record for this long -> WARN),
    ``rx_queue_bytes`` (received bytes held at most; the oldest are dropped and counted),
    ``poll_byte_budget`` (bytes parsed per poll at most); with them the device's own
    parameters, all from ``sensor_drivers.core.parameters.serial_driver_parameters(sensor_key)``
    (the default ``baud_rate`` is the device's), before :meth:`configure` runs.
    """

    sensor_key = ''
    """Mission sensor name (wind, odour, ...): the launcher passes the mission's
    ``hardware: {<sensor>: {port, baud, calibration_file, i2c_bus}}`` as the shared parameters
    ``<sensor>_port``, ``<sensor>_baud``, ``<sensor>_calibration_file``, ``<sensor>_i2c_bus``;
    when set they take precedence over ``port``, ``baud_rate`` and ``calibration_file``."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        # transport, mission hardware and device parameters, from the ROS-free table
        for name, default in serial_driver_parameters(self.sensor_key).items():
            self.declare_parameter(name, default)
        self.robot_id = robot_id_of(self)
        self._parser = None
        self.rejects = RejectCounter()
        self.configure()
        port = self.setting('port')
        if not port:
            raise ValueError(f'{node_name}: parameter port (or {self.sensor_key}_port / '
                             f'{self.sensor_key}_i2c_bus) is empty: give a device path, a '
                             'pyserial URL or i2c:///dev/i2c-N')
        self.port = port
        transport = self._make_transport(port)
        self.link = ReconnectingLink(transport,
                                     float(self.get_parameter('reconnect_backoff_min').value),
                                     float(self.get_parameter('reconnect_backoff_max').value),
                                     on_connect=self._on_connect_thread)
        self.stale_timeout = float(self.get_parameter('stale_timeout').value)
        self.poll_byte_budget = int(self.get_parameter('poll_byte_budget').value)
        if self.poll_byte_budget < 1:
            raise ValueError(f'{node_name}: parameter poll_byte_budget must be >= 1, got '
                             f'{self.poll_byte_budget}')
        self.rx_queue = ReceiveQueue(int(self.get_parameter('rx_queue_bytes').value))
        self.tx_queue: 'queue.Queue[bytes]' = queue.Queue()
        self.rate = RateMeter()
        self.handler_errors = 0
        self.last_record_t: Optional[float] = None
        self._reported_drops = 0
        self._stop = threading.Event()
        self._reconnected = threading.Event()
        self.poll_period = float(self.get_parameter('poll_period').value)
        self.diagnostics = Diagnostics(self, f'{self.robot_id}/{node_name}', port,
                                       float(self.get_parameter('diagnostic_period').value))
        self.diagnostics.add(self._link_status)
        self.diagnostics.add(reject_task(self.rejects))
        self.create_timer(self.poll_period, self._drain)
        self._thread = threading.Thread(target=self._reader, name=f'{node_name}-reader',
                                        daemon=True)
        self._thread.start()

    i2c_device: Optional[str] = None
    """Board kind (wind/odour/ir) when the driver also accepts ``port: i2c:///dev/i2c-N``."""

    def setting(self, name: str) -> Any:
        """Value of ``port``, ``baud_rate`` or ``calibration_file``, mission setting first."""
        if self.sensor_key:
            if name == 'port':
                bus = self.get_parameter(f'{self.sensor_key}_i2c_bus').value
                if bus:
                    return bus if bus.startswith('i2c://') else f'i2c://{bus}'
            mission_name = {'port': 'port', 'baud_rate': 'baud',
                            'calibration_file': 'calibration_file'}[name]
            value = self.get_parameter(f'{self.sensor_key}_{mission_name}').value
            if value:
                return value
        return self.get_parameter(name).value

    def _make_transport(self, port: str) -> Any:
        if not port.startswith('i2c://'):
            return SerialTransport(port, int(self.setting('baud_rate')))
        if self.i2c_device is None:
            raise ValueError(f'{self.get_name()}: parameter port: this device has no I2C '
                             f'interface ({port})')
        if getattr(self, 'protocol', 'binary') != 'binary':
            raise ValueError(f'{self.get_name()}: parameter protocol must be binary with an '
                             'i2c:// port')
        bus_path, address = parse_i2c_url(port)
        bus = I2CTransport(bus_path, address if address is not None
                           else ADDRESSES[self.i2c_device])
        interval = float(getattr(self, 'interval_ms', 50)) / 1000.0
        return I2CBoardStream(bus, self.i2c_device, poll_interval=interval)

    # ---- subclass interface --------------------------------------------------------------
    def configure(self) -> None:
        """Read the device parameters, build ``self._parser`` and publishers (subclasses).

        Runs before the reader thread starts; a malformed parameter raises ``ValueError``
        naming it.
        """
        raise NotImplementedError

    @property
    def parser(self) -> Any:
        """The stream parser (subclasses set ``self._parser``)."""
        return self._parser

    def on_bytes(self, data: bytes, t: float) -> None:
        """Handle received bytes in the executor thread (subclasses override)."""
        raise NotImplementedError

    def on_connect(self) -> bytes:
        """Bytes to send after every (re)connection, e.g. the stream command."""
        return b''

    def send(self, data: bytes) -> None:
        """Queue bytes for the device (written by the reader thread)."""
        if data:
            self.tx_queue.put(bytes(data))

    def record_received(self, t: Optional[float] = None) -> None:
        """Note one valid record received at ``t`` (node clock, s; default now)."""
        self.rate.tick()
        self.last_record_t = self.now() if t is None else t

    def now(self) -> float:
        """Node clock time (s): sim time under ``use_sim_time``."""
        return self.get_clock().now().nanoseconds * 1e-9

    def guarded(self, callback: Callable, name: Optional[str] = None) -> Callable:
        """``callback`` with exceptions logged and counted in :attr:`rejects`, never raised."""
        return guarded(self, self.rejects, callback, name)

    # ---- threads ---------------------------------------------------------------------------
    def _on_connect_thread(self, link: ReconnectingLink) -> None:
        self._reconnected.set()
        link.transport.write(self.on_connect())

    def _receive_time(self) -> float:
        # the node clock read in this thread at receipt (rcl reads it atomically); under
        # use_sim_time that is the sim time when the bytes arrived, whatever the executor lag
        try:
            return self.get_clock().now().nanoseconds * 1e-9
        except Exception:  # noqa: BLE001 - the clock goes away while the node is destroyed
            return math.nan

    def _reader(self) -> None:
        while not self._stop.is_set():
            now = time.monotonic()
            while not self.tx_queue.empty():
                data = self.tx_queue.get_nowait()
                self.link.write(now, data)
            data = self.link.read(now, READ_CHUNK)
            if data:
                self.rx_queue.put(self._receive_time(), data)
            elif not self.link.connected:
                self._stop.wait(min(max(self.link.seconds_until_retry(now), 0.01), 0.2))
            else:
                # register-polled transports (I2C) return at once: pace them
                self._stop.wait(getattr(self.link.transport, 'poll_interval', 0.0))

    def _drain(self) -> None:
        if self._reconnected.is_set():
            self._reconnected.clear()
            reset = getattr(self.parser, 'reset_stream', None)
            if callable(reset):
                reset()
        # one slice per poll: a flood is parsed at most poll_byte_budget bytes (and about half
        # a poll period of work) at a time, so timers and /diagnostics keep their period
        deadline = time.monotonic() + max(0.5 * self.poll_period, 0.005)
        budget = self.poll_byte_budget
        now = None
        while budget > 0 and time.monotonic() < deadline:
            chunks = self.rx_queue.take(min(budget, DRAIN_SLICE))
            if not chunks:
                break
            for t, data in chunks:
                budget -= len(data)
                if not math.isfinite(t):
                    now = self.now() if now is None else now
                    t = now
                try:
                    self.on_bytes(data, t)
                except Exception as error:  # noqa: BLE001 - a driver must survive any input
                    self.handler_errors += 1
                    self.get_logger().error(f'input handling failed: {error!r}',
                                            throttle_duration_sec=5.0)

    def _link_status(self) -> Tuple[int, str, Dict[str, object]]:
        now = self.now()
        counters = dict(self.link.counters)
        counters.update(self.rx_queue.counters)
        counters.update({f'parser_{k}': v for k, v in self.parser.counters.items()})
        counters.update(getattr(self, 'diagnostics_counters', {}))
        counters['bad_frames'] = self.parser.bad_frames
        counters['handler_errors'] = self.handler_errors
        counters['rate_hz'] = f'{self.rate.update(now):.2f}'
        counters['connected'] = self.link.connected
        age = math.inf if self.last_record_t is None else now - self.last_record_t
        counters['last_record_age_s'] = f'{age:.2f}'
        dropped = self.rx_queue.dropped_bytes - self._reported_drops
        self._reported_drops = self.rx_queue.dropped_bytes
        if not self.link.connected:
            return ERROR, f'disconnected from {self.port}: {self.link.last_error}', counters
        if dropped:
            return WARN, (f'receive queue full: {dropped} bytes dropped in the last period '
                          f'(input faster than it is parsed)'), counters
        if age > self.stale_timeout:
            return WARN, f'no valid record for {age:.1f} s', counters
        return OK, f'streaming from {self.port}', counters

    def close(self) -> None:
        """Stop the reader thread and close the device (idempotent)."""
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout=2.0)
        self.link.close()

    def destroy_node(self) -> None:
        """Stop the reader thread, then destroy the node."""
        self.close()
        super().destroy_node()
