"""QoS profiles of the topic contracts (docs/CONTRACTS.md).

- :data:`SENSOR_QOS`: sensor streams, best effort, volatile, depth 10;
- :data:`RELIABLE_QOS`: commands, status, diagnostics, reliable, volatile, depth 10;
- :data:`LATCHED_QOS`: configuration published once (``world/info``), reliable,
  transient local, depth 1, so late joiners get it;
- :data:`SNAPSHOT_QOS`: large periodic snapshots where only the latest matters
  (``world/filaments``), reliable, volatile, depth 1;
- :data:`ACOUSTIC_QOS`: acoustic frames, reliable, volatile, depth 50 (bursts of frames must
  not be dropped: the channel itself models loss);
- :func:`reliable`: reliable, volatile, keep-last of any depth.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def reliable(depth: int) -> QoSProfile:
    """Return a reliable, volatile, keep-last QoS profile.

    Parameters
    ----------
    depth : int
        History depth (messages kept per topic).

    Returns
    -------
    QoSProfile
        The profile.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                        reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
RELIABLE_QOS = reliable(10)
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
SNAPSHOT_QOS = reliable(1)
ACOUSTIC_QOS = reliable(50)
