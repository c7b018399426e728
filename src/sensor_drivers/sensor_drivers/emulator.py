"""Emulated devices on pseudo-terminals, for tests and for hardware drivers in the sim graph.

:class:`PtyDevice` owns a pty pair and a stable symlink (the "device path" a driver opens);
:meth:`PtyDevice.unplug` closes it (the driver sees EIO, like a pulled USB adapter) and
:meth:`PtyDevice.replug` creates a new pty behind the same symlink. Board emulators turn
physical values into the bytes the real board (or our serial bridge, PROTOCOLS.md) sends.
No ROS, no clock: callers say when to emit.
"""

from __future__ import annotations

import os
import pathlib
import select
import tty
from typing import Optional, Sequence, Union

from sensor_drivers.core.ir_board import IrBoardModel
from sensor_drivers.core.records import OdourVoc, RabRaw, SalinitySample, WindRaw, record_frame
from sensor_drivers.core.wind_estimator import ThermistorRingModel


class PtyDevice:
    """A pseudo-terminal whose slave is reachable through ``link_path``.

    Parameters
    ----------
    link_path : str or Path
        Symlink created (and re-pointed on replug) to the current pty slave.
    """

    def __init__(self, link_path: Union[str, pathlib.Path]) -> None:
        self.link_path = pathlib.Path(link_path)
        self.master: Optional[int] = None
        self.slave: Optional[int] = None
        self.replug()

    @property
    def plugged(self) -> bool:
        """True while the pty exists."""
        return self.master is not None

    def replug(self) -> None:
        """Create a new pty and point the symlink at it."""
        self.unplug()
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        temporary = self.link_path.with_name(self.link_path.name + '.new')
        if temporary.is_symlink() or temporary.exists():
            temporary.unlink()
        temporary.symlink_to(os.ttyname(self.slave))
        os.replace(temporary, self.link_path)

    def unplug(self) -> None:
        """Close the pty: readers get EIO, the symlink dangles."""
        for fd in (self.master, self.slave):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self.master = self.slave = None

    def write(self, data: bytes, timeout: float = 2.0) -> int:
        """Send bytes to the driver; return how many were sent.

        Bytes are dropped while unplugged (as on a real cable) and when the pty stays full
        for ``timeout`` s (the reader is not keeping up: a real UART would overrun).
        """
        if self.master is None:
            return 0
        view = memoryview(bytes(data))
        sent = 0
        while view:
            try:
                written = os.write(self.master, view)
            except BlockingIOError:
                _, writable, _ = select.select([], [self.master], [], timeout)
                if not writable:
                    break
                continue
            except OSError:
                break
            view = view[written:]
            sent += written
        return sent

    def read(self, timeout: float = 0.0) -> bytes:
        """Return what the driver wrote (b'' if nothing within ``timeout`` s)."""
        if self.master is None:
            return b''
        ready, _, _ = select.select([self.master], [], [], timeout)
        if not ready:
            return b''
        try:
            return os.read(self.master, 4096)
        except (BlockingIOError, OSError):
            return b''

    def close(self) -> None:
        """Unplug and remove the symlink."""
        self.unplug()
        if self.link_path.is_symlink():
            self.link_path.unlink()


class OdourBoardEmulator:
    """VOC board: concentration -> raw counts ``baseline + gain * c`` (clipped to u16)."""

    def __init__(self, baseline: int = 18000, gain: float = 1000.0, pump: int = 0) -> None:
        self.baseline = int(baseline)
        self.gain = float(gain)
        self.pump = int(pump)
        self.sample = 0
        self.seq = 0

    def counts(self, concentration: float) -> int:
        """Raw ADC counts for a concentration (sensor-independent units)."""
        return int(min(max(round(self.baseline + self.gain * concentration), 0), 65535))

    def frame(self, concentration: float, t_ms: int = 0) -> bytes:
        """One ODOR_VOC binary frame."""
        self.sample = (self.sample + 1) % 65536
        self.seq = (self.seq + 1) % 256
        record = OdourVoc(t_ms % 2 ** 32, self.sample, (self.counts(concentration), 0, 0),
                          (4096, self.pump, 4096))
        return record_frame(record, self.seq)


class WindBoardEmulator:
    """Wind board: raw NTC vectors (from any ``raw(direction, speed)`` model) as frames."""

    def __init__(self, ring: ThermistorRingModel) -> None:
        self.ring = ring
        self.sample = 0
        self.seq = 0

    def frame(self, direction: float, speed: float, t_ms: int = 0) -> bytes:
        """One WIND_RAW binary frame for flow from ``direction`` (rad, robot frame)."""
        self.sample = (self.sample + 1) % 65536
        self.seq = (self.seq + 1) % 256
        raw = tuple(int(v) for v in self.ring.raw(direction, speed))
        return record_frame(WindRaw(t_ms % 2 ** 32, self.sample, raw), self.seq)


class IrBoardEmulator:
    """IR board: (sender, range, bearing) -> RAB_RAW frames via the inverse board model."""

    def __init__(self, model: Optional[IrBoardModel] = None) -> None:
        self.model = model or IrBoardModel()
        self.sample = 0
        self.seq = 0

    def frame(self, sender_id: int, range_m: float, bearing: float, t_ms: int = 0) -> bytes:
        """One RAB_RAW binary frame."""
        self.sample = (self.sample + 1) % 65536
        self.seq = (self.seq + 1) % 256
        rssi: Sequence[int] = self.model.synthesise(range_m, bearing)
        return record_frame(RabRaw(t_ms % 2 ** 32, self.sample, sender_id, tuple(rssi)),
                            self.seq)


def salinity_frame(seq: int, sample: int, salinity: float, temperature: float = 15.0,
                   conductivity: float = 4.2) -> bytes:
    """One SALINITY binary frame (the line form is ``encode_sentence('SAL', ...)``)."""
    return record_frame(SalinitySample(0, sample % 65536, salinity, temperature, conductivity),
                        seq)
