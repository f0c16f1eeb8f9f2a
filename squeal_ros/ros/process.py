"""Process-level start-up and shutdown shared by the node executables.

rclpy's own SIGINT handler shuts the context down *before* the nodes are destroyed; the
Fast DDS teardown that follows intermittently crashed at interpreter exit (SIGSEGV after
the last Python frame, seen about once in ten SIGINT shutdowns here).  The executables
therefore install plain Python handlers (SIGINT -> KeyboardInterrupt, SIGTERM likewise),
spin in short slices so the handler runs promptly, and tear down in the safe order:
executor, nodes, then the context.
"""

from __future__ import annotations

import signal
from typing import Any, Callable, Dict, Iterable

import rclpy
from rclpy.executors import Executor
from rclpy.signals import SignalHandlerOptions

SPIN_SLICE = 0.1  # s: upper bound of the reaction time to a signal


def _interrupt(signum, frame):  # pragma: no cover - exercised by the process tests
    raise KeyboardInterrupt


def init(args=None) -> Dict[int, Any]:
    """rclpy.init without rclpy's signal handlers; SIGINT/SIGTERM raise KeyboardInterrupt.

    Returns the previous handlers, for :func:`shutdown` to restore (``main`` may run
    in-process, e.g. in tests).
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    return {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}


def spin(executor: Executor, until: Callable[[], bool] = lambda: False) -> None:
    """Spin in short slices until ``until()`` is true or the context is shut down."""
    while rclpy.ok() and not until():
        executor.spin_once(timeout_sec=SPIN_SLICE)


def shutdown(executor: Executor | None, nodes: Iterable,
             saved_handlers: Dict[int, Any] | None = None) -> None:
    """Safe teardown: executor first, then the nodes, then the context; restore handlers."""
    if executor is not None:
        executor.shutdown()
    for node in nodes:
        if node is not None:
            node.destroy_node()
    rclpy.try_shutdown()
    for sig, handler in (saved_handlers or {}).items():
        signal.signal(sig, handler)
