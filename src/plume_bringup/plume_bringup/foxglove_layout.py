"""Foxglove layouts for the missions: ``python -m plume_bringup.foxglove_layout MISSION``.

Writes a layout (Foxglove's exported-layout JSON: ``configById`` + ``layout`` tree) whose
panels name the mission's own robots, so it opens a live bridge (``plume-launch MISSION
--foxglove``) or a recorded bag (``bag/segment_*/*.mcap``) ready to read:

- a **3D** panel in the ``map`` frame: the plume filaments and the source
  (``/world/markers``), the robots (their ``/tf`` frames, and their ``ground_truth/odom``
  poses as arrows), the formation edges in the markers;
- **odour** per robot over time (``<robot>/odour.value``);
- the **wind** estimate per tracer (``tracer/status.wind_direction_map``) and the tracer
  **mode** per robot (a state-transitions panel), with **s_cw** (``crosswind_scale``);
- for a follower: **δ** and **ε** (``follower/status.differential_mode_error``,
  ``common_mode_error``), the filtered **ranges** to both leaders and the raw acoustic ranges;
- ``/diagnostics`` as raw messages.

The committed layouts in ``config/foxglove/`` are this module's output for the default tunnel
mission and the Part V triangle (``test_foxglove_layout.py`` keeps them in step).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Dict, List

#: the committed layouts: file name in config/foxglove -> mission
COMMITTED = {'tunnel.json': 'tunnel_rectangle5', 'marine.json': 'marine_triangle_a'}

TRACER_ROLES = ('tracer', 'marine_leader', 'baseline')


def _plot(title: str, paths: List[str]) -> Dict[str, Any]:
    return {'title': title, 'paths': [{'value': p, 'enabled': True,
                                       'timestampMethod': 'headerStamp'} for p in paths],
            'showXAxisLabels': True, 'showYAxisLabels': True, 'showLegend': True,
            'legendDisplay': 'floating', 'isSynced': True, 'xAxisVal': 'timestamp'}


def _split(first: Any, second: Any, direction: str, percentage: float = 50.0
           ) -> Dict[str, Any]:
    return {'first': first, 'second': second, 'direction': direction,
            'splitPercentage': percentage}


def _stack(panels: List[str], direction: str = 'column') -> Any:
    if len(panels) == 1:
        return panels[0]
    half = len(panels) // 2
    return _split(_stack(panels[:half], direction), _stack(panels[half:], direction),
                  direction, 100.0 * half / len(panels))


def layout_for(mission) -> Dict[str, Any]:
    """Return the layout of a loaded :class:`plume_bringup.mission.Mission`."""
    robots = [r.name for r in mission.robots]
    tracers = [r.name for r in mission.robots if r.role in TRACER_ROLES]
    followers = [r.name for r in mission.robots if r.role == 'follower']
    marine = any(r.platform == 'medusa' for r in mission.robots)
    config: Dict[str, Any] = {}
    topics = {'/world/markers': {'visible': True}}
    topics.update({f'/{r}/ground_truth/odom': {'visible': True, 'type': 'arrow'}
                   for r in robots})
    config['3D!scene'] = {
        'followTf': 'map', 'followMode': 'follow-none',
        'cameraState': {'perspective': True, 'distance': 60.0 if marine else 14.0,
                        'phi': 45.0, 'thetaOffset': 90.0,
                        'targetOffset': [20.0 if marine else 7.0, 12.0 if marine else 1.9, 0.0]},
        'scene': {'enableStats': False}, 'transforms': {'showLabel': True},
        'topics': topics,
        'layers': {'grid': {'layerId': 'foxglove.Grid', 'visible': True, 'frameLocked': True,
                            'size': 60 if marine else 20, 'divisions': 20}}}
    right: List[str] = []
    config['Plot!odour'] = _plot('odour per robot', [f'/{r}/odour.value' for r in robots])
    right.append('Plot!odour')
    if tracers:
        config['Plot!wind'] = _plot('wind estimate (rad, map frame)',
                                    [f'/{r}/tracer/status.wind_direction_map' for r in tracers])
        config['StateTransitions!mode'] = {
            'title': 'tracer mode', 'isSynced': True,
            'paths': [{'value': f'/{r}/tracer/status.mode', 'timestampMethod': 'headerStamp'}
                      for r in tracers]}
        config['Plot!scale'] = _plot('s_cw', [f'/{r}/tracer/status.crosswind_scale'
                                              for r in tracers])
        right += ['Plot!wind', 'StateTransitions!mode', 'Plot!scale']
    if followers:
        config['Plot!errors'] = _plot('follower δ and ε (m)', [
            f'/{f}/follower/status.{field}' for f in followers
            for field in ('differential_mode_error', 'common_mode_error')])
        config['Plot!ranges'] = _plot('ranges to the leaders (m)', [
            f'/{f}/follower/status.{field}' for f in followers
            for field in ('range_a', 'range_b')] + [f'/{f}/modem/range.range'
                                                    for f in followers])
        right += ['Plot!errors', 'Plot!ranges']
    config['RawMessages!diagnostics'] = {'topicPath': '/diagnostics', 'diffEnabled': False,
                                         'expansion': 'collapse'}
    right.append('RawMessages!diagnostics')
    return {'configById': config, 'globalVariables': {}, 'userNodes': {},
            'playbackConfig': {'speed': 1.0},
            'layout': _split('3D!scene', _stack(right), 'row', 55.0)}


def layout_paths(mission) -> List[tuple]:
    """Return every ``(topic, field)`` the mission's layout shows (field '' for whole topics)."""
    out = []
    for panel in layout_for(mission)['configById'].values():
        for path in panel.get('paths', []):
            topic, _, field = path['value'].partition('.')
            out.append((topic, field))
        out += [(topic, '') for topic in panel.get('topics', {})]
        if 'topicPath' in panel:
            out.append((panel['topicPath'], ''))
    return out


def main(argv=None) -> int:
    """Print the layout of a mission, or (``--write``) rewrite the committed layouts."""
    from plume_bringup.mission import config_root, load_mission
    parser = argparse.ArgumentParser(prog='python -m plume_bringup.foxglove_layout',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('mission', nargs='?', help='mission name or file')
    parser.add_argument('--write', action='store_true',
                        help='rewrite config/foxglove/*.json (the committed layouts)')
    args = parser.parse_args(argv)
    if args.write:
        folder = config_root() / 'foxglove'
        folder.mkdir(exist_ok=True)
        for name, mission in COMMITTED.items():
            text = json.dumps(layout_for(load_mission(mission)), indent=1,
                              ensure_ascii=False)
            (folder / name).write_text(text + '\n')
        return 0
    if not args.mission:
        parser.error('give a MISSION or --write')
    sys.stdout.write(json.dumps(layout_for(load_mission(args.mission)), indent=1,
                                ensure_ascii=False) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
