"""World configurations of the thesis scenarios.

Frame (docs/CONTRACTS.md): x, y horizontal, z up. Airborne: the wind blows towards -x, so the
source is at large x and robots move upwind = +x; crosswind is y. Marine: z = -depth, and the
current also flows towards -x (the vehicles move up-flow = +x).

``build(name, **overrides)`` returns a fresh config dict. Overrides are either flat keys
(``growth_rate=1e-3``, ``wind_speed=0.5``, ``source_height=0.25``, ``time_step=0.016``, ...,
see :data:`FLAT_OVERRIDES`) or whole sections merged into the config (``plume={...}``,
``flow={...}``, ``acoustic={...}``, ``radio={...}``, ``salinity={...}``, ``arena={...}``,
``source={...}``, ``tracking={...}`` (the overhead tracker of the metrics,
:func:`plume_bringup.evaluation.metrics.measured_tracks`),
``vehicles={platform: {option: value}}`` for per-platform vehicle defaults,
e.g. ``vehicles={'flyer': {'z_limits': [0.15, 0.6]}}``). Unknown keys raise ``ValueError``
naming them.

``name`` may also be a YAML file (``config/scenarios/*.yaml``): ``{base: <scenario>, <overrides>}``
builds on a named scenario; a file without ``base`` is a complete config (it must have
``arena``). Relative paths are tried as given, then under ``config/scenarios/``.

=================  =========================================================================
webots             Webots replica (18.1): arena 20 m x 4 m x 2 m, source 1 m from the inlet,
                   centred, floor level; 1 m/s laminar wind; robots start ~14 m downwind.
wide_plume         webots with the wide plume of Fig 18.3 (growth_rate = 1e-3 m^2/s).
wind_tunnel        DISAL wind tunnel replica (18.2): 14.5 m x 3.5 m x 1.6 m, source 0.8 m
                   downwind of the inlet at crosswind 1.9 m; robots start ~13 m downwind.
                   The Webots-style plume (laminar, smooth) and ground-truth tracks.
wind_tunnel_trial  The real Khepera III trials of 18.2 in that tunnel: an intermittent
                   plume (fewer, narrower filaments), a mildly turbulent wind (2.3 deg
                   direction wander, 2 s correlation) and the overhead tracker's jitter,
                   low-pass filtered before the metrics (``tracking``, 18.2.2). Its sensor
                   boards (MiCS counts, biased wind and IR units) are the drivers of
                   ``config/params/drivers_tunnel_trial.yaml``; every calibrated value and
                   its source: docs/fidelity.md.
wind_tunnel_3d     wind_tunnel with a raised source (Chapter 20; ``source_height``, default
                   0.18 m as in Fig 20.2; Webots runs used 0-1 m).
webots_3d          webots with a raised source (Table 20.1 heights 0.10-0.30 m).
lagoon             Lisbon Oceanarium lagoon (6.2, Part III): 330 m x 180 m x 5 m, still
                   water, no plume, sea water at 35 ppt; acoustic ranging between vehicles.
freshwater_plume   Part V (25.1): 108 m x 40 m x 4 m volume, 5 cm/s current, near-surface
                   freshwater plume (~75 m x 25 m x 2 m at 34.98 ppt) from a surface hose.
=================  =========================================================================
"""

from __future__ import annotations

import copy
from typing import Any, Dict

SECTIONS = ('plume', 'flow', 'acoustic', 'radio', 'salinity', 'arena', 'source', 'vehicles',
            'tracking')

TOP_LEVEL_KEYS = {'scenario', 'description', 'time_step', 'arena', 'source', 'plume', 'flow',
                  'salinity', 'acoustic', 'radio', 'odour_from_salinity', 'suggested_start',
                  'vehicles', 'tracking'}

#: flat override key -> (section, field)
FLAT_OVERRIDES = {
    'growth_rate': ('plume', 'growth_rate'),
    'release_rate': ('plume', 'release_rate'),
    'release_mode': ('plume', 'release_mode'),
    'initial_width': ('plume', 'initial_width'),
    'random_walk_std': ('plume', 'random_walk_std'),
    'molecules_per_filament': ('plume', 'molecules_per_filament'),
    'concentration_scale': ('plume', 'concentration_scale'),
    'max_filaments': ('plume', 'max_filaments'),
    'cutoff_widths': ('plume', 'cutoff_widths'),
    'plume_warmup': ('plume', 'warmup'),
    'source_radius': ('source', 'radius'),
    'flow_model': ('flow', 'model'),
    'direction_std': ('flow', 'direction_std'),
    'speed_std': ('flow', 'speed_std'),
    'correlation_time': ('flow', 'correlation_time'),
    'flow_file': ('flow', 'file'),
    'sound_speed': ('acoustic', 'sound_speed'),
    'reply_latency': ('acoustic', 'reply_latency'),
    'range_noise_std': ('acoustic', 'range_noise_std'),
    'outlier_probability': ('acoustic', 'outlier_probability'),
    'acoustic_loss_probability': ('acoustic', 'loss_probability'),
    'radio_loss_probability': ('radio', 'loss_probability'),
    'salinity_file': ('salinity', 'file'),
}

#: flat keys with special handling
SPECIAL_OVERRIDES = ('time_step', 'wind_speed', 'current_speed', 'source_position',
                     'source_height', 'source_crosswind', 'wide_plume', 'odour_from_salinity',
                     'scenario', 'description')


def _airborne(name: str, length: float, width: float, height: float, source_x: float,
              source_y: float, source_z: float, start_x: float, description: str) -> dict:
    return {
        'scenario': name,
        'description': description,
        'time_step': 0.032,                       # s, Webots basic step (18.1)
        'arena': {'min': [0.0, 0.0, 0.0], 'max': [length, width, height]},
        'source': {'position': [source_x, source_y, source_z], 'radius': 0.02},
        'plume': {'model': 'filament', 'release_rate': 100.0, 'initial_width': 0.1,
                  'growth_rate': 4.0e-7, 'random_walk_std': 0.1,
                  'molecules_per_filament': 8.3e9, 'concentration_scale': 1.0e-10,
                  'max_filaments': 4000},
        'flow': {'model': 'uniform', 'velocity': [-1.0, 0.0, 0.0]},
        'acoustic': {},
        'radio': {'loss_probability': 0.0},
        'suggested_start': {'x': start_x, 'y': source_y},
    }


def _webots() -> dict:
    return _airborne('webots', 20.0, 4.0, 2.0, 19.0, 2.0, 0.0, 5.0,
                     'Webots wind-tunnel replica (18.1)')


def _wind_tunnel() -> dict:
    # 6.1 gives a usable volume of 12 m x 3.5 m x 1.6 m, yet 18.2 places the source 0.8 m
    # from the inlet and the robots ~13 m downwind of it: the arena is made 14.5 m long so
    # both hold (source at x = 13.7 m, robots from x ~ 0.7 m).
    return _airborne('wind_tunnel', 14.5, 3.5, 1.6, 13.7, 1.9, 0.0, 0.7,
                     'DISAL wind tunnel replica (18.2)')


#: the real-trial tunnel (docs/fidelity.md gives each value's source and the figure it matches)
TRIAL_PLUME = {'release_rate': 25.0, 'initial_width': 0.07, 'random_walk_std': 0.1}
TRIAL_FLOW = {'model': 'meandering', 'velocity': [-1.0, 0.0, 0.0], 'direction_std': 0.04,
              'speed_std': 0.05, 'correlation_time': 2.0}
TRIAL_TRACKING = {'rate': 10.0, 'jitter_std': 0.01, 'lowpass_cutoff': 0.5, 'lowpass_order': 2}


def _wind_tunnel_trial() -> dict:
    cfg = _wind_tunnel()
    cfg['scenario'] = 'wind_tunnel_trial'
    cfg['description'] = 'DISAL wind tunnel, real Khepera III trials (18.2): intermittent plume'
    cfg['plume'].update(TRIAL_PLUME)
    cfg['flow'] = copy.deepcopy(TRIAL_FLOW)
    cfg['tracking'] = dict(TRIAL_TRACKING)
    return cfg


def _marine(name: str, length: float, width: float, depth: float, description: str) -> dict:
    return {
        'scenario': name,
        'description': description,
        'time_step': 0.032,
        'arena': {'min': [0.0, 0.0, -depth], 'max': [length, width, 0.0]},
        'source': {'position': [length / 2, width / 2, 0.0], 'radius': 0.005},
        'plume': {'model': 'none'},
        'flow': {'model': 'uniform', 'velocity': [0.0, 0.0, 0.0]},
        'salinity': {'model': 'uniform', 'ambient': 35.0},
        'acoustic': {'sound_speed': 1500.0, 'reply_latency': 0.5, 'range_noise_std': 0.2},
        'radio': {'loss_probability': 0.0},
    }


def _lagoon() -> dict:
    cfg = _marine('lagoon', 330.0, 180.0, 5.0, 'Lisbon Oceanarium lagoon (6.2, 12.3)')
    cfg['suggested_start'] = {'x': 300.0, 'y': 160.0}
    return cfg


def _freshwater() -> dict:
    cfg = _marine('freshwater_plume', 108.0, 40.0, 4.0,
                  'Near-surface freshwater plume in a 5 cm/s current (25.1)')
    cfg['source'] = {'position': [100.0, 20.0, 0.0], 'radius': 0.005}
    cfg['flow'] = {'model': 'uniform', 'velocity': [-0.05, 0.0, 0.0]}
    cfg['salinity'] = {'model': 'analytic', 'length': 75.0, 'width': 25.0, 'depth': 2.0,
                       'ambient': 35.0}
    cfg['odour_from_salinity'] = True
    cfg['suggested_start'] = {'x': 15.0, 'y': 20.0}
    return cfg


def _builders() -> Dict[str, Any]:
    def webots_3d():
        cfg = _webots()
        cfg['scenario'] = 'webots_3d'
        cfg['description'] = 'Webots replica with a raised source (20.2)'
        cfg['source']['position'][2] = 0.18
        # the Webots supervisor moved the flyer freely (z bias from 0.15 m, sources up to 1 m)
        cfg['vehicles'] = {'flyer': {'z_limits': [0.0, 2.0]}}
        return cfg

    def wind_tunnel_3d():
        cfg = _wind_tunnel()
        cfg['scenario'] = 'wind_tunnel_3d'
        cfg['description'] = 'Wind tunnel with a raised source and the traversing system (20.2)'
        cfg['source']['position'][2] = 0.18
        return cfg

    def wide_plume():
        cfg = _webots()
        cfg['scenario'] = 'wide_plume'
        cfg['description'] = 'Webots replica, wide plume of Fig 18.3'
        cfg['plume']['growth_rate'] = 1.0e-3
        return cfg

    return {'webots': _webots, 'wide_plume': wide_plume, 'wind_tunnel': _wind_tunnel,
            'wind_tunnel_trial': _wind_tunnel_trial, 'wind_tunnel_3d': wind_tunnel_3d,
            'webots_3d': webots_3d, 'lagoon': _lagoon, 'freshwater_plume': _freshwater}


SCENARIOS = tuple(_builders())


def build(name: str, **overrides) -> dict:
    """Return the world config of scenario ``name`` with ``overrides`` applied.

    Parameters
    ----------
    name : str
        one of :data:`SCENARIOS`.
    **overrides
        flat keys (:data:`FLAT_OVERRIDES`, :data:`SPECIAL_OVERRIDES`) or whole sections.

    Raises
    ------
    ValueError
        for an unknown scenario or override key, or a malformed override value.
    """
    builders = _builders()
    if str(name).endswith(('.yaml', '.yml')):
        return _from_file(str(name), overrides)
    if name not in builders:
        raise ValueError(f'unknown scenario {name!r}; known: {sorted(builders)}')
    cfg = builders[name]()
    for key, value in overrides.items():
        if key in SECTIONS:
            if not isinstance(value, dict):
                raise ValueError(f'override {key} must be a mapping, got {value!r}')
            section = cfg.setdefault(key, {})
            if key == 'salinity' and 'model' in value and value['model'] != section.get('model'):
                cfg[key] = copy.deepcopy(value)
            elif key == 'vehicles':
                for platform, options in value.items():
                    if not isinstance(options, dict):
                        raise ValueError(f'override vehicles.{platform} must be a mapping')
                    section.setdefault(platform, {}).update(copy.deepcopy(options))
            else:
                section.update(copy.deepcopy(value))
        elif key in FLAT_OVERRIDES:
            section, field = FLAT_OVERRIDES[key]
            cfg.setdefault(section, {})[field] = value
        elif key == 'time_step':
            cfg['time_step'] = _positive(key, value)
        elif key == 'wind_speed' or key == 'current_speed':
            speed = float(value)
            if speed < 0:
                raise ValueError(f'override {key} must be >= 0, got {value!r}')
            cfg['flow']['velocity'] = [-speed, 0.0, 0.0]
        elif key == 'source_position':
            pos = [float(v) for v in value]
            if len(pos) != 3:
                raise ValueError(f'override source_position must be 3 numbers, got {value!r}')
            cfg['source']['position'] = pos
        elif key == 'source_height':
            cfg['source']['position'][2] = float(value)
        elif key == 'source_crosswind':
            cfg['source']['position'][1] = float(value)
        elif key == 'wide_plume':
            if value:
                cfg['plume']['growth_rate'] = 1.0e-3
        elif key == 'odour_from_salinity':
            cfg['odour_from_salinity'] = bool(value)
        elif key in ('scenario', 'description'):
            cfg[key] = str(value)
        else:
            known = sorted(set(FLAT_OVERRIDES) | set(SPECIAL_OVERRIDES) | set(SECTIONS))
            raise ValueError(f'unknown world override {key!r}; known: {known}')
    # Keep the plume source on the world source.
    if 'plume' in cfg and cfg['plume'].get('model', 'filament') == 'filament':
        cfg['plume']['source_position'] = list(cfg['source']['position'])
        cfg['plume']['source_radius'] = cfg['source'].get('radius', 0.02)
    unknown = set(cfg) - TOP_LEVEL_KEYS
    if unknown:
        raise ValueError(f'world config: unknown top-level key(s) {sorted(unknown)}')
    return cfg


def _from_file(path: str, overrides: dict) -> dict:
    """Build a scenario from a YAML file (see the module docstring)."""
    import pathlib

    from plume_common import yaml_io
    candidates = [pathlib.Path(path), pathlib.Path('config/scenarios') / path]
    found = next((p for p in candidates if p.is_file()), None)
    if found is None:
        tried = [str(c) for c in candidates]
        raise ValueError(f'scenario file {path!r} not found (tried {tried})')
    with open(found) as f:
        data = yaml_io.safe_load(f.read()) or {}
    if not isinstance(data, dict):
        raise ValueError(f'scenario file {found}: expected a mapping')
    data = dict(data)
    if 'base' in data:
        base = data.pop('base')
        merged = {**data, **overrides}
        cfg = build(base, **merged)
        cfg['scenario'] = str(data.get('scenario', found.stem))
        return cfg
    if 'arena' not in data:
        raise ValueError(f'scenario file {found}: needs either base (a scenario name) or arena')
    cfg = copy.deepcopy(data)
    cfg.setdefault('scenario', found.stem)
    for key, value in overrides.items():
        if key in SECTIONS and isinstance(value, dict):
            cfg.setdefault(key, {}).update(value)
        elif key in TOP_LEVEL_KEYS:
            cfg[key] = value
        else:
            raise ValueError(f'override {key!r} is not a top-level key or section of a complete '
                             f'scenario file; known: {sorted(TOP_LEVEL_KEYS)}')
    unknown = set(cfg) - TOP_LEVEL_KEYS
    if unknown:
        raise ValueError(f'scenario file {found}: unknown top-level key(s) {sorted(unknown)}')
    return cfg


def _positive(key: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'override {key} must be a number, got {value!r}') from None
    if not v > 0:
        raise ValueError(f'override {key} must be > 0, got {value!r}')
    return v


def main(argv=None) -> None:
    """Print the full config of a scenario as YAML: ``python -m plume_sim.core.scenarios``."""
    import argparse

    import yaml
    parser = argparse.ArgumentParser(description='Print a world scenario config as YAML.')
    parser.add_argument('name', nargs='?', default='wind_tunnel',
                        help=f'scenario name ({", ".join(SCENARIOS)}) or YAML file')
    args = parser.parse_args(argv)
    print(yaml.safe_dump(build(args.name), sort_keys=False), end='')


if __name__ == '__main__':
    main()
