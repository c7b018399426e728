"""Where a recording's rosbag2 segments are, and the recorder's parameters (ROS-free: the
analysis, the runner and the mission loader use it).
"""

from __future__ import annotations

import pathlib
from typing import Any, Dict, List

#: the recorder node's ROS parameters (``plume_bringup.recorder.Recorder`` declares these):
#: name -> default
RECORDER_PARAMETERS: Dict[str, Any] = {
    'bag_path': 'bags/recording',   # directory of the segments
    'segment_duration': 30.0,       # s of steady time per segment
    'storage': 'mcap',              # mcap | sqlite3
    'discovery_period': 0.5,        # s between topic discoveries
    'throttle_topics': [''],        # 'topic:period_s': at most one message per period
}


def segment_paths(bag_dir) -> List[pathlib.Path]:
    """Return the complete segments (folders with metadata.yaml) of a recording, in order."""
    bag_dir = pathlib.Path(bag_dir)
    if (bag_dir / 'metadata.yaml').exists():
        return [bag_dir]
    return sorted(p.parent for p in bag_dir.glob('segment_*/metadata.yaml'))
