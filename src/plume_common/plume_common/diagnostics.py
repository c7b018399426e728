"""``/diagnostics`` for every node: a minimal updater, a rate meter and the reject task.

``diagnostic_updater`` is not available as a wheel, so :class:`Diagnostics` publishes
``diagnostic_msgs/DiagnosticArray`` on ``/diagnostics`` itself (reliable, depth 10).
:func:`reject_task` turns a :class:`plume_common.guards.RejectCounter` into a diagnostics task:
the counts by reason, WARN when the rejects of the last period exceed a fraction of its inputs.
"""

from __future__ import annotations

from typing import Callable, Dict, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from plume_common.guards import RejectCounter, guard
from plume_common.qos import RELIABLE_QOS

OK, WARN, ERROR, STALE = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR,
                          DiagnosticStatus.STALE)

Task = Callable[[], Tuple[int, str, Dict[str, object]]]


class Diagnostics:
    """Minimal diagnostic updater publishing on ``/diagnostics``.

    Parameters
    ----------
    node : Node
        Owner node.
    name : str
        Status name, e.g. ``k1/wind_driver``.
    hardware_id : str
        Device identifier (port or ``sim``).
    period : float
        s between publications (node clock; 0 disables the timer, use :meth:`publish`).
    """

    def __init__(self, node: Node, name: str, hardware_id: str, period: float = 1.0) -> None:
        self.node = node
        self.name = name
        self.hardware_id = hardware_id
        self.publisher = node.create_publisher(DiagnosticArray, '/diagnostics', RELIABLE_QOS)
        self.tasks: List[Callable[[], Tuple[int, str, Dict[str, object]]]] = []
        self.timer = node.create_timer(period, self.publish) if period > 0 else None

    def add(self, task: Callable[[], Tuple[int, str, Dict[str, object]]]) -> None:
        """Add a task returning ``(level, message, {key: value})``; the worst level wins."""
        self.tasks.append(task)

    def status(self) -> DiagnosticStatus:
        """Build the current status from every task."""
        level, messages, values = OK, [], []
        for task in self.tasks:
            try:
                task_level, message, items = task()
            except Exception as error:  # noqa: BLE001 - a broken task must not stop the rest
                task_level, message = ERROR, f'diagnostics task failed: {error!r}'
                items = {'task_errors': 1}
            level = max(level, task_level)
            if message:
                messages.append(message)
            values += [KeyValue(key=str(k), value=str(v)) for k, v in items.items()]
        return DiagnosticStatus(level=level, name=self.name, message='; '.join(messages) or 'ok',
                                hardware_id=self.hardware_id, values=values)

    def publish(self) -> None:
        """Publish one DiagnosticArray now."""
        array = DiagnosticArray()
        array.header.stamp = self.node.get_clock().now().to_msg()
        array.status = [self.status()]
        self.publisher.publish(array)


class RateMeter:
    """Messages per second over the last diagnostics period (wall-independent: node clock)."""

    def __init__(self) -> None:
        self.count = 0
        self.last_count = 0
        self.last_t: Optional[float] = None
        self.rate = 0.0

    def tick(self) -> None:
        """Count one message."""
        self.count += 1

    def update(self, t: float) -> float:
        """Return the rate (Hz) since the previous call at time ``t`` (s)."""
        if self.last_t is not None and t > self.last_t:
            self.rate = (self.count - self.last_count) / (t - self.last_t)
        self.last_t, self.last_count = t, self.count
        return self.rate


def reject_task(counter: RejectCounter, warn_fraction: float = 0.05,
                label: str = 'inputs') -> Task:
    """Return a :class:`Diagnostics` task reporting ``counter``.

    The task is OK, or WARN when more than ``warn_fraction`` of the inputs of the last period
    were rejected (or any callback has raised).
    """
    def task() -> Tuple[int, str, Dict[str, object]]:
        rejects, fraction = counter.window()
        values = counter.as_dict()
        raised = any(reason.startswith('exception_') for reason in counter.rejected)
        if rejects and (fraction > warn_fraction or raised):
            return WARN, f'{rejects} {label} rejected in the last period ({fraction:.0%})', values
        return OK, '', values
    return task


def guarded(node: Node, counter: RejectCounter, callback: Callable, name: Optional[str] = None):
    """Return ``callback`` wrapped by :func:`plume_common.guards.guard`, logging via ``node``.

    Errors are logged at most once per 5 s; an exception is counted in ``counter`` and never
    escapes the executor.
    """
    return guard(callback, counter,
                 lambda text: node.get_logger().error(text, throttle_duration_sec=5.0), name)
