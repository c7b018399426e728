"""Check a recorded bag's frames: every stamped message's frame reaches ``map`` in its TF tree.

``python -m plume_bringup.tf_check BAG`` prints one line per problem and exits 1 when there
is any. The tree is the union of every transform on ``/tf`` and ``/tf_static`` in the bag.
The frames checked are every ``header.frame_id`` of every message that has a header, the
``child_frame_id`` of odometry, and the frames of the markers (``MarkerArray`` entries), except
the types of :data:`NOT_SPATIAL`. The rules are :mod:`plume_common.frames`.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
from typing import Dict, List, Set, Tuple

from plume_common.frames import frame_problems

from plume_bringup.bagfiles import segment_paths

#: stamped types that describe no place (their empty frame_id is the ROS convention)
NOT_SPATIAL = ('rosgraph_msgs/msg/Clock', 'diagnostic_msgs/msg/DiagnosticArray')


def bag_frames(bag: pathlib.Path, max_per_topic: int = 50
               ) -> Tuple[Dict[str, str], Dict[str, Set[str]]]:
    """Return ``(parents, used)``: the TF tree (child -> parent) and frame -> topics using it.

    Transforms are read in full; other topics up to ``max_per_topic`` messages each (their
    frames do not change over a run).
    """
    from rosbags.highlevel import AnyReader
    parents: Dict[str, str] = {}
    used: Dict[str, Set[str]] = {}
    seen: Dict[str, int] = {}

    def use(frame: str, topic: str) -> None:
        used.setdefault(frame, set()).add(topic)

    with AnyReader(segment_paths(bag)) as reader:
        for connection, _, raw in reader.messages():
            topic = connection.topic
            if topic not in ('/tf', '/tf_static'):
                seen[topic] = seen.get(topic, 0) + 1
                if seen[topic] > max_per_topic:
                    continue
            msg = reader.deserialize(raw, connection.msgtype)
            if topic in ('/tf', '/tf_static'):
                for transform in msg.transforms:
                    parents[transform.child_frame_id] = transform.header.frame_id
                continue
            header = getattr(msg, 'header', None)
            if header is not None and connection.msgtype not in NOT_SPATIAL:
                use(header.frame_id, topic)
            child = getattr(msg, 'child_frame_id', None)
            if child is not None:
                use(child, topic)
            for marker in getattr(msg, 'markers', []) or []:
                use(marker.header.frame_id, topic)
    return parents, used


def check_bag(bag: pathlib.Path) -> List[str]:
    """Return the frame problems of a recorded bag (empty when every frame reaches ``map``)."""
    parents, used = bag_frames(pathlib.Path(bag))
    problems = []
    for line in frame_problems(parents, used):
        frame = line.split("'")[1] if "'" in line else ''
        topics = ', '.join(sorted(used.get(frame, [])))[:200]
        problems.append(f'{line} (on {topics})' if topics else line)
    return problems


def main(argv=None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog='python -m plume_bringup.tf_check',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('bag', type=pathlib.Path, help='a run\'s bag directory')
    args = parser.parse_args(argv)
    problems = check_bag(args.bag)
    for line in problems:
        print(line)
    if not problems:
        print(f'{args.bag}: every frame reaches map')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
