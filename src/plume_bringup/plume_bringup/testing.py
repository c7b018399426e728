"""Shared helpers for node and multi-process tests (ROS-aware, but no fixtures of their own).

The root ``conftest.py`` turns these into pytest fixtures, so individual tests never set
``ROS_DOMAIN_ID`` or ``ROS_AUTOMATIC_DISCOVERY_RANGE`` themselves.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from typing import Callable, Iterable, Optional


def loopback_environment(domain_id: int, base: Optional[dict] = None) -> dict:
    """Return a copy of ``base`` (default ``os.environ``) with DDS pinned to loopback.

    Parameters
    ----------
    domain_id : int
        ROS_DOMAIN_ID to use (distinct per test run so concurrent runs cannot hear each other).
    base : dict, optional
        Environment to start from.
    """
    env = dict(os.environ if base is None else base)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def spin_until(executor, predicate: Callable[[], bool], timeout: float,
               step: float = 0.05) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout`` wall seconds pass.

    Returns the final value of the predicate. This is a condition wait with a deadline,
    not a sleep: it returns as soon as the condition holds.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return bool(predicate())


def wait_until(predicate: Callable[[], bool], timeout: float, what: str,
               step: float = 0.05) -> None:
    """Poll ``predicate()`` until it holds; AssertionError naming ``what`` after ``timeout`` s.

    For conditions outside an executor (a file appearing, a process printing a line): a
    condition wait with a deadline, returning as soon as it holds.
    """
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout} s waiting for {what}')
        time.sleep(step)


def start_process(args: Iterable[str], env: dict, log_path: str) -> subprocess.Popen:
    """Start a child Python process in its own session, output to ``log_path``."""
    log = open(log_path, 'wb')
    return subprocess.Popen([sys.executable, *args], env=env, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)


def stop_process(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    """Stop a child started by :func:`start_process` with SIGINT, then SIGKILL; return its code."""
    import signal
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=timeout)
    return proc.returncode
