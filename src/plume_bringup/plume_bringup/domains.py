"""Reserve a ROS_DOMAIN_ID that no other run on this machine is using.

Concurrent runs (several test sessions, a demo and a benchmark) that picked the same domain
would hear each other's /clock and topics. :func:`reserve_domain` takes an exclusive
``flock`` on ``<tmp>/plume_ros_domains/<id>.lock`` for a random free id in 1..232 (the Fast DDS
port range) and keeps it for the life of the process; child processes inherit the id through
the environment. Locks vanish with their process, so a crash never leaks a domain.
"""

from __future__ import annotations

import fcntl
import os
import pathlib
import random
import tempfile

DOMAIN_MIN, DOMAIN_MAX = 1, 232
_held = {}


def reserve_domain(rng: random.Random = None) -> int:
    """Return a domain id locked for this process (the same one on repeated calls)."""
    if _held:
        return next(iter(_held))
    folder = pathlib.Path(tempfile.gettempdir()) / 'plume_ros_domains'
    folder.mkdir(exist_ok=True)
    rng = rng or random.SystemRandom()
    candidates = list(range(DOMAIN_MIN, DOMAIN_MAX + 1))
    rng.shuffle(candidates)
    for domain in candidates:
        handle = open(folder / f'{domain}.lock', 'w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        _held[domain] = handle
        return domain
    raise RuntimeError('every ROS domain id 1..232 is in use on this machine')


def ensure_domain() -> int:
    """Use ROS_DOMAIN_ID if the caller set one, else reserve one and export it."""
    if os.environ.get('ROS_DOMAIN_ID'):
        return int(os.environ['ROS_DOMAIN_ID'])
    domain = reserve_domain()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    return domain
