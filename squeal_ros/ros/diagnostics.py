"""A small ``/diagnostics`` updater following the ``diagnostic_updater`` conventions.

The python ``diagnostic_updater`` is not available as a wheel.  This one keeps a set of named
statuses (``"<node>: <task>"``), publishes them all as one ``diagnostic_msgs/DiagnosticArray``
on the absolute ``/diagnostics`` topic every ``period`` seconds (steady clock, so it keeps
reporting when a simulated clock is paused) and immediately when a status changes level or
message.  Stamps come from the node clock (they follow ``use_sim_time``).  Numbers are
formatted with ``%.6g`` so PlotJuggler and similar tools can plot them.
"""

from __future__ import annotations

import math
import threading
from typing import Any, Dict, Mapping, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
STALE = DiagnosticStatus.STALE

LEVEL_NAMES = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR', STALE: 'STALE'}


def format_value(value: Any) -> str:
    """String form of a diagnostic value (plain float text for numbers)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        if math.isnan(value):
            return 'nan'
        return f'{value:.6g}'
    if isinstance(value, (list, tuple)):
        return ', '.join(format_value(v) for v in value)
    return str(value)


class DiagnosticsUpdater:
    """Named statuses of one node, published on ``/diagnostics``.

    ``set(task, level, message, values)`` replaces a task's status; a change of level or
    message publishes at once (``force_update``), otherwise the periodic timer publishes.
    """

    def __init__(self, node, hardware_id: str = '', period: float = 1.0,
                 topic: str = '/diagnostics', qos_depth: int = 10, callback_group=None):
        self._node = node
        self._prefix = node.get_name()
        self.hardware_id = hardware_id
        self._lock = threading.Lock()
        self._status: Dict[str, Tuple[bytes, str, Dict[str, str]]] = {}
        self._pub = node.create_publisher(DiagnosticArray, topic, qos_depth)
        self._timer = None
        if period:
            self._timer = node.create_timer(period, self.force_update,
                                            callback_group=callback_group,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.published = 0

    def name(self, task: str) -> str:
        """Full status name ``"<node>: <task>"``."""
        return f'{self._prefix}: {task}'

    def set(self, task: str, level: bytes, message: str,
            values: Optional[Mapping[str, Any]] = None, publish_on_change: bool = True) -> bool:
        """Set one status; returns True (and publishes) if its level or message changed."""
        vals = {str(k): format_value(v) for k, v in (values or {}).items()}
        with self._lock:
            old = self._status.get(task)
            self._status[task] = (level, message, vals)
            changed = old is None or old[0] != level or old[1] != message
        if changed and publish_on_change:
            self.force_update()
        return changed

    def get(self, task: str) -> Optional[Tuple[bytes, str, Dict[str, str]]]:
        """(level, message, values) of a task, or None."""
        with self._lock:
            return self._status.get(task)

    def message(self) -> DiagnosticArray:
        """The current statuses as a DiagnosticArray stamped with the node clock."""
        arr = DiagnosticArray()
        arr.header.stamp = self._node.get_clock().now().to_msg()
        with self._lock:
            items = list(self._status.items())
        for task, (level, message, vals) in items:
            arr.status.append(DiagnosticStatus(
                level=level, name=self.name(task), message=message,
                hardware_id=self.hardware_id,
                values=[KeyValue(key=k, value=v) for k, v in vals.items()]))
        return arr

    def force_update(self) -> None:
        """Publish all statuses now."""
        if self._pub is None:
            return
        try:
            self._pub.publish(self.message())
            self.published += 1
        except Exception:  # context shutting down: nothing left to report to
            pass

    def destroy(self) -> None:
        """Release the timer and the publisher."""
        if self._timer is not None:
            self._node.destroy_timer(self._timer)
            self._timer = None
        if self._pub is not None:
            self._node.destroy_publisher(self._pub)
            self._pub = None
