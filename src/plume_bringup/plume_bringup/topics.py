"""Topic discovery with raw subscriptions, shared by the graph's observers (bridge, probes).

:class:`TopicDiscovery` lists the graph's topics on every call of :meth:`TopicDiscovery.discover`
and subscribes to each new one with raw CDR (no deserialisation) and a QoS matched to its
publishers, by the recorder's rule (:func:`plume_bringup.bagfiles.narrowed_qos`): best effort
when any publisher is best effort, transient local when all are (so latched messages are
delivered). When a publisher with a looser QoS joins (e.g. best effort on a reliable topic),
the subscription is re-created with the new match.
:func:`parse_throttle` reads the ``'topic:period_s'`` entries that the recorder and the bridge
share; :func:`schema_text` gives the ``ros2msg`` definition text the bags embed.
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Dict, Iterable, Optional, Tuple

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

SKIPPED_TOPICS = ('/parameter_events',)


def parse_throttle(entries: Iterable[str]) -> Dict[str, float]:
    """Parse ``'topic:period_s'`` entries (empty entries skipped); ValueError names a bad one."""
    out: Dict[str, float] = {}
    for entry in entries:
        if not entry:
            continue
        topic, _, period = str(entry).rpartition(':')
        try:
            out[topic] = float(period)
        except ValueError:
            raise ValueError(f"parameter throttle_topics: expected 'topic:period_s', "
                             f'got {entry!r}') from None
        if not topic or out[topic] < 0.0:
            raise ValueError(f"parameter throttle_topics: expected 'topic:period_s' with a "
                             f'period >= 0, got {entry!r}')
    return out


def message_class(type_name: str):
    """Import the rclpy class for ``pkg/msg/Type``."""
    package, _, name = type_name.split('/')
    module = __import__(f'{package}.msg', fromlist=[name])
    return getattr(module, name)


def publisher_offer(info) -> Tuple[bool, bool]:
    """Return a publisher's (reliable, transient_local) offer (from its endpoint info)."""
    qos = info.qos_profile
    return (qos.reliability == ReliabilityPolicy.RELIABLE,
            qos.durability == DurabilityPolicy.TRANSIENT_LOCAL)


def live_qos(profile: Tuple[bool, bool]) -> QoSProfile:
    """Return a keep-last QoS (depth 100) for a (reliable, transient_local) profile."""
    reliable, latched = profile
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=100,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


@functools.lru_cache(maxsize=1)
def typestore():
    """Return rosbags' Jazzy typestore with every ``.msg`` of ``plume_msgs`` registered."""
    import pathlib

    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for package in ('plume_msgs',):
        try:
            share = pathlib.Path(get_package_share_directory(package))
        except PackageNotFoundError:
            continue
        for msg_file in sorted((share / 'msg').glob('*.msg')):
            types.update(get_types_from_msg(msg_file.read_text(),
                                            f'{package}/msg/{msg_file.stem}'))
    store.register(types)
    return store


def schema_text(type_name: str) -> str:
    """Return the ``ros2msg`` definition of ``pkg/msg/Type`` with its dependencies appended."""
    text, _ = typestore().generate_msgdef(type_name, ros_version=2)
    return text


class TopicDiscovery:
    """Subscribe to every topic of the graph with raw CDR and publisher-matched QoS.

    Parameters
    ----------
    node : Node
        The node that owns the subscriptions.
    on_message : callable
        ``on_message(topic, data: bytes)`` for every message received.
    on_new_topic : callable, optional
        ``on_new_topic(topic, type_name) -> bool`` before the first subscription; False skips
        the topic for good.
    skip : iterable of str
        Topics never subscribed.
    """

    def __init__(self, node: Node, on_message: Callable[[str, bytes], None],
                 on_new_topic: Optional[Callable[[str, str], bool]] = None,
                 skip: Iterable[str] = SKIPPED_TOPICS) -> None:
        self.node = node
        self.on_message = on_message
        self.on_new_topic = on_new_topic
        self.skip = set(skip)
        self.types: Dict[str, str] = {}
        self.skipped: Dict[str, str] = {}
        self.subscriptions: Dict[str, Any] = {}
        self._qos: Dict[str, Tuple[int, int]] = {}
        self.rematched = 0

    schema_text = staticmethod(schema_text)

    def discover(self) -> None:
        """Subscribe to new topics, and re-match a topic whose publishers' QoS changed.

        The profile is :func:`plume_bringup.bagfiles.narrowed_qos` of the publishers' offers
        (the recorder's rule: it only ever loosens). At a re-match the new subscription is
        created before the old one goes, so the live view has no gap (it may repeat a few
        messages).
        """
        from plume_bringup.bagfiles import narrowed_qos
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.skip or topic in self.skipped or not types:
                continue
            type_name = types[0]
            publishers = self.node.get_publishers_info_by_topic(topic)
            if not publishers:
                continue            # known only from a subscriber so far: match QoS later
            profile = narrowed_qos(self._qos.get(topic),
                                   [publisher_offer(p) for p in publishers])
            if topic in self.subscriptions and self._qos[topic] == profile:
                continue
            if topic not in self.types:
                try:
                    message_class(type_name)
                except (ImportError, AttributeError, ValueError):
                    self.node.get_logger().warning(
                        f'cannot import {type_name}; not subscribing to {topic}')
                    self.skipped[topic] = type_name
                    continue
                if self.on_new_topic is not None and not self.on_new_topic(topic, type_name):
                    self.skipped[topic] = type_name
                    continue
                self.types[topic] = type_name
            old = self.subscriptions.get(topic)
            self._qos[topic] = profile
            self.subscriptions[topic] = self.node.create_subscription(
                message_class(self.types[topic]), topic,
                functools.partial(self.on_message, topic), live_qos(profile), raw=True)
            if old is not None:
                self.node.destroy_subscription(old)
                self.rematched += 1
