"""Scenario runs and their plots: wide plume (Fig 18.3), plume finding (19.1), source
declaration (19.2) and windless tracing (19.3, Fig 19.1), on the headless runner.

``scenario_plots(out_dir)`` runs each scenario once (seeded) and writes one PNG per scenario;
``SCENARIOS`` holds the missions so tests and the lead's tools can run them too.
"""

from __future__ import annotations

import math
import pathlib
from typing import Dict, List, Mapping, Optional

import numpy as np

from formation_control.core import MODE_NAMES
from formation_control.headless import run_mission

#: Scenario missions (seeded runs of the headless runner).
SCENARIOS: Dict[str, Mapping] = {
    # Fig 18.3: three robots in a line, centred in a wide plume (gamma = 1e-3 m^2/s), close
    # together; the formation widens on the odour and then traces the plume edges.
    # Deviation: plume_sim integrates (7.16) per second (w^2 grows at gamma m^2/s); the thesis'
    # Webots plug-in applied w += gamma / (2 w) once per 32 ms step, i.e. w^2 grows at
    # gamma / 0.032 s. To reproduce the plume of Fig 18.3 we pass that equivalent rate.
    'wide_plume': {'scenario': 'wide_plume', 'params': 'tracer_webots',
                   'world_overrides': {'growth_rate': 1.0e-3 / 0.032},
                   'formation': 'line3_webots', 'duration': 260.0,
                   'start': {'recipe': 'centre', 'x': 5.0, 'spacing': 0.2},
                   'param_overrides': {'crosswind_scale_initial': 0.2,
                                       'crosswind_scale_min': 0.15,
                                       'crosswind_scale_max': 1.5},
                   'record_status': True, 'record_period': 1.0},
    # 19.1: diagonal formation moving crosswind (to the left) from outside the plume, wind
    # speed dependent spacing (19.2)-(19.3), switch to tracing above the threshold.
    'plume_finding': {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel',
                      'formation': 'line3', 'finding_formation': 'diagonal3',
                      'duration': 400.0,
                      'start': {'recipe': 'right', 'offset': 1.45, 'x': 7.0},
                      'param_overrides': {'initial_mode': 'finding', 'finding_threshold': 1000.0,
                                          'finding_direction': 1.0},
                      'record_status': True, 'record_period': 1.0},
    # 19.2: rectangle whose front and back robots differ along the upwind axis; the run goes
    # on past the source until c_f << c_b over the window declares it.
    'source_declaration': {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel',
                           'formation': 'rectangle5_tunnel', 'duration': 400.0,
                           'stop_on_arrival': False,
                           'start': {'recipe': 'right', 'x': 0.7},
                           'param_overrides': {'source_declaration': True,
                                               'crosswind_gain': 1.5e-5,
                                               'declaration_window': 6.0,
                                               'declaration_ratio': 0.25,
                                               'declaration_min_back': 50.0},
                           'record_status': True, 'record_period': 1.0},
    # 19.3-19.7: windless controller (compass heading, PID on the centring error) in the
    # 1 m/s tunnel, as Fig 19.1a.
    'windless': {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel', 'formation': 'line3',
                 'duration': 400.0, 'start': {'recipe': 'right', 'x': 0.7},
                 'param_overrides': {'initial_mode': 'windless', 'windless_heading': 0.0,
                                     'windless_kp': 3.0, 'windless_ki': 0.01,
                                     'centring_gain': 4000.0},
                 'record_status': True, 'record_period': 1.0},
    # 19.3, Fig 19.1b: still air, the tunnel flooded with odour for ten minutes first
    # (config/missions/windless_line3_still.yaml), start 2 m downwind and 0.5 m right
    'windless_still': {'scenario': 'wind_tunnel', 'params': 'tracer_tunnel', 'formation': 'line3',
                       'duration': 300.0,
                       'world_overrides': {'wind_speed': 0.0, 'plume_warmup': 600.0,
                                           'release_rate': 10.0, 'max_filaments': 6000,
                                           'molecules_per_filament': 8.3e10},
                       'start': {'recipe': 'centre', 'x': 11.7, 'offset': 0.0, 'y': 1.4},
                       'param_overrides': {'initial_mode': 'windless', 'windless_heading': 0.0,
                                           'windless_kp': 3.0, 'windless_ki': 0.01},
                       'record_status': True, 'record_period': 1.0},
}


def _plot_tracks(ax, result: Mapping, connect_every: float = 40.0) -> None:
    poses, times = result['poses'], result['times']
    for k, rid in enumerate(result['robots']):
        ax.plot(poses[:, k, 0], poses[:, k, 1], lw=1.2, label=rid)
    marks = np.arange(times[0], times[-1], connect_every)
    for tm in marks:
        i = int(np.argmin(np.abs(times - tm)))
        ax.plot(poses[i, :, 0], poses[i, :, 1], 'k-', lw=0.6, alpha=0.7)
    source = result['source']
    ax.plot(source[0], source[1], 'ks', ms=6, label='source')
    lo, hi = result['arena']
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel('x (upwind) [m]')
    ax.set_ylabel('y (crosswind) [m]')
    ax.set_aspect('equal')


def _plume_snapshot(ax, scenario: str, overrides: Mapping, seed: int, t: float) -> None:
    """Draw the filaments of the scenario's plume at time ``t`` (same world seed)."""
    from plume_sim.core.scenarios import build
    from plume_sim.core.world import World
    world = World.from_config(build(scenario, **dict(overrides or {})), [], seed)
    while world.t < t:
        world.step()
    pos, width = world.filaments()
    if len(pos):
        ax.scatter(pos[:, 0], pos[:, 1], s=np.clip(width * 40, 0.5, 8), c='tab:blue',
                   alpha=0.15, lw=0)


def _span(result: Mapping) -> np.ndarray:
    """Crosswind span of the formation (max y - min y over the robots) per sample, m."""
    y = result['poses'][:, :, 1]
    return y.max(axis=1) - y.min(axis=1)


def scenario_plots(out_dir: pathlib.Path, seed: int = 0,
                   only: Optional[List[str]] = None) -> List[pathlib.Path]:
    """Run the scenarios of :data:`SCENARIOS` once and write ``<name>.png``; return paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, mission in SCENARIOS.items():
        if only and name not in only:
            continue
        result = run_mission(mission, seed)
        fig, axes = plt.subplots(2, 1, figsize=(10, 7), gridspec_kw={'height_ratios': [2, 1]})
        _plume_snapshot(axes[0], mission['scenario'], mission.get('world_overrides'), seed,
                        min(60.0, result['end_time']))
        _plot_tracks(axes[0], result, 35.0 if name == 'wide_plume' else 40.0)
        status = result['status']
        lead = result['robots'][len(result['robots']) // 2]
        log = status[lead]
        t = np.array([e['t'] for e in log])
        title = f'{name}: alpha = {100 * result["alpha"]:.2f} %, ' \
                f'epsilon = {result["epsilon"]:.3f} m, reached = {result["reached"]}'
        if name == 'wide_plume':
            # the same start in the standard plume (gamma = 4e-7 m^2/s) for comparison
            standard = run_mission(dict(mission, scenario='webots',
                                        world_overrides={'growth_rate': 4.0e-7 / 0.032}), seed)
            for res, label in ((result, 'wide plume, gamma = 1e-3 m^2 per step'),
                               (standard, 'standard plume, gamma = 4e-7 m^2 per step')):
                moving = res['times'] >= 15.0
                axes[1].plot(res['centroid'][moving, 0], _span(res)[moving], label=label)
            axes[1].set_xlabel('centroid x (upwind) [m]')
            axes[1].set_ylabel('formation span [m]')
            mid = [float(np.median(_span(r)[(r['centroid'][:, 0] > 7) &
                                            (r['centroid'][:, 0] < 12)]))
                   for r in (result, standard)]
            title += f'\nmedian span 7-12 m: wide {mid[0]:.2f} m vs standard {mid[1]:.2f} m'
            t = None
        elif name == 'plume_finding':
            modes = np.array([e['mode'] for e in log])
            axes[1].plot(t, modes, drawstyle='steps-post')
            axes[1].set_yticks(sorted(set(modes.tolist())))
            axes[1].set_yticklabels([MODE_NAMES[m] for m in sorted(set(modes.tolist()))])
            switch = t[np.argmax(modes == 2)] if np.any(modes == 2) else math.nan
            title += f', tracing from t = {switch:.0f} s'
        elif name == 'source_declaration':
            axes[1].plot(t, [e['odour'] for e in log], label=f'{lead} max-filtered odour')
            axes[1].set_ylabel('odour (sensor units)')
            final = result['centroid'][-1]
            title += (f'\ndeclared at t = {result["declared_time"]:.0f} s, centroid '
                      f'{final[0] - result["source"][0]:+.2f} m upwind of the source')
            axes[0].plot(final[0], final[1], 'r*', ms=12, label='declared')
        else:
            axes[1].plot(t, [e['omega'] for e in log], label='omega (centre robot)')
            axes[1].set_ylabel('omega [rad/s]')
        if t is not None:
            axes[1].set_xlabel('t [s]')
        if axes[1].get_legend_handles_labels()[0]:
            axes[1].legend(loc='best', fontsize=8)
        axes[0].legend(loc='upper left', fontsize=7, ncol=3)
        axes[0].set_title(title, fontsize=9)
        fig.tight_layout()
        path = out_dir / f'{name}.png'
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
