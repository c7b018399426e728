"""Thesis-style plots: one recorded mission (``plume-analyze``) and the experiments' figures.

The experiments' figures (:mod:`plume_bringup.experiments`) are drawn from the tracks files
the sweeps keep (:func:`plume_bringup.sweep.load_tracks`: ground-truth tracks at the world's
odometry period, the controllers' status every 0.5 s, the follower's received ranges) and from
the per-run rows: the scenario figures of Chapters 18-19 (:func:`scenario_plots`), the
follower's Figs 12.x and 13.1 and the loss sweep (:func:`follower_plots`) and Fig 25.3
(:func:`part_v_plot`).
"""

from __future__ import annotations

import math
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np
from plume_common.angles import wrap_angles
from formation_control.core import MODE_NAMES, MODE_SOURCE_DECLARED
from plume_sim.core.world import World

FORMATION_DRAW_PERIOD = 40.0  # s, as in Figs 18.3, 18.8, 18.10, 25.3


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def trajectories(data: Dict, path: pathlib.Path, tracers: List[str]) -> None:
    """Robots' paths over the plume, formation outline every 40 s (Figs 18.3, 18.8, 25.3)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 4.5))
    if data.get('filaments') is not None:
        fx, fy = data['filaments']
        ax.scatter(fx, fy, s=2, c='tab:orange', alpha=0.25, linewidths=0, label='filaments')
    odom = data['odom']
    for robot, track in sorted(odom.items()):
        ax.plot(track[:, 1], track[:, 2], lw=1.0, label=robot)
    members = [r for r in (tracers or sorted(odom)) if r in odom]
    edges = [(a, b) for a, b in data.get('edges', []) if a in odom and b in odom]
    if members:
        t0 = max(odom[m][0, 0] for m in members)
        t1 = min(odom[m][-1, 0] for m in members)
        for t in np.arange(t0, t1 + 1e-9, FORMATION_DRAW_PERIOD):
            at = {m: [np.interp(t, odom[m][:, 0], odom[m][:, k]) for k in (1, 2)]
                  for m in members}
            for a, b in edges:                   # the formation graph's edges
                ax.plot([at[a][0], at[b][0]], [at[a][1], at[b][1]], 'k-', lw=0.6, alpha=0.6)
            points = np.array(list(at.values()))
            ax.plot(points[:, 0], points[:, 1], 'ko', ms=2.5)
    info = data.get('world_info')
    if info is not None:
        ax.plot(info.source_position.x, info.source_position.y, 'r*', ms=14, label='source')
        ax.set_xlim(info.arena_min.x, info.arena_max.x)
        ax.set_ylim(info.arena_min.y, info.arena_max.y)
        ax.set_title(f'{info.scenario} (seed {info.seed}): trajectories, formation every '
                     f'{FORMATION_DRAW_PERIOD:.0f} s')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_aspect('equal', adjustable='box')
    ax.legend(loc='upper left', fontsize=7, ncol=4)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _per_robot_series(data: Dict, path: pathlib.Path, measured_key: str, title: str,
                      draw) -> None:
    """One panel per robot with measured and tracer series; ``draw(ax, robot)`` fills it."""
    plt = _pyplot()
    robots = sorted(set(data[measured_key]) | set(data['tracer']))
    fig, axes = plt.subplots(len(robots) or 1, 1, figsize=(9, 1.8 * max(len(robots), 1)),
                             sharex=True, squeeze=False)
    for ax, robot in zip(axes[:, 0], robots):
        draw(ax, robot)
        ax.legend(loc='upper left', fontsize=7)
    axes[-1, 0].set_xlabel('t [s]')
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def odour(data: Dict, path: pathlib.Path) -> None:
    """Raw and max-filtered odour per robot (Figs 18.6, 18.11)."""
    def draw(ax, robot):
        if robot in data['odour']:
            ax.plot(data['odour'][robot][:, 0], data['odour'][robot][:, 2], lw=0.5,
                    color='0.6', label='raw - baseline')
        if robot in data['tracer']:
            ax.plot(data['tracer'][robot][:, 0], data['tracer'][robot][:, 2], lw=1.0,
                    color='tab:red', label='max-filtered')
        ax.set_ylabel(robot)
    _per_robot_series(data, path, 'odour', 'odour readings', draw)


def wind(data: Dict, path: pathlib.Path) -> None:
    """Measured and filtered wind direction per robot (Figs 18.5, 18.12)."""
    def draw(ax, robot):
        if robot in data['wind']:
            ax.plot(data['wind'][robot][:, 0], np.degrees(data['wind'][robot][:, 1]), '.',
                    ms=1, color='0.6', label='measured (robot frame)')
        if robot in data['tracer']:
            ax.plot(data['tracer'][robot][:, 0], np.degrees(data['tracer'][robot][:, 3]),
                    lw=1.0, color='tab:blue', label='Kalman (robot frame)')
        ax.set_ylabel(f'{robot} [deg]')
        ax.set_ylim(-180, 180)
    _per_robot_series(data, path, 'wind', 'wind direction (comes from)', draw)


def follower(data: Dict, path: pathlib.Path) -> None:
    """Follower ranges and errors (Figs 12.1b, 12.2b, 12.4)."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    for robot, status in sorted(data['follower'].items()):
        axes[0].plot(status[:, 0], status[:, 3], lw=0.8, label=f'{robot} range A')
        axes[0].plot(status[:, 0], status[:, 4], lw=0.8, label=f'{robot} range B')
        axes[1].plot(status[:, 0], status[:, 1], lw=0.8, label=f'{robot} ε (common mode)')
        axes[1].plot(status[:, 0], status[:, 2], lw=0.8, label=f'{robot} δ (differential)')
    axes[0].set_ylabel('range [m]')
    axes[1].set_ylabel('error [m]')
    axes[1].set_xlabel('t [s]')
    for ax in axes:
        ax.legend(loc='upper right', fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_all(data: Dict, folder: pathlib.Path, tracers: List[str]) -> pathlib.Path:
    """Write every plot that the recording has data for into ``folder``; return it."""
    folder.mkdir(parents=True, exist_ok=True)
    if data['odom']:
        trajectories(data, folder / 'trajectories.png', tracers)
    if data['odour'] or data['tracer']:
        odour(data, folder / 'odour.png')
    if data['wind'] or data['tracer']:
        wind(data, folder / 'wind.png')
    if data['follower']:
        follower(data, folder / 'follower_ranges.png')
    return folder


# ----------------------------------------------------------------------------- experiments
def _load(path) -> Optional[Dict[str, Any]]:
    from plume_bringup.sweep import load_tracks
    path = pathlib.Path(path) if path else None
    return load_tracks(path) if path is not None and path.exists() else None


def _run_world(meta: Mapping[str, Any], seed: int, t: float):
    """Return the mission's world (no robots) stepped to ``t`` s: the same plume realisation."""
    world = World.from_config(dict(meta['world']), [], seed)
    while world.t < t - 1e-9:
        world.step()
    return world


def _common_times(run: Mapping[str, Any], robots: Sequence[str]) -> np.ndarray:
    return np.asarray(run['tracks'][robots[0]], float)[:, 0]


def _centroid(run: Mapping[str, Any], robots: Sequence[str]) -> np.ndarray:
    times = _common_times(run, robots)
    return np.mean([np.column_stack([np.interp(times, run['tracks'][r][:, 0],
                                               run['tracks'][r][:, k]) for k in (1, 2)])
                    for r in robots], axis=0)


def _span(run: Mapping[str, Any], robots: Sequence[str]) -> np.ndarray:
    """Crosswind span of the formation (max y - min y over the robots) per sample, m."""
    times = _common_times(run, robots)
    y = np.array([np.interp(times, run['tracks'][r][:, 0], run['tracks'][r][:, 2])
                  for r in robots])
    return y.max(axis=0) - y.min(axis=0)


def _tracks_axes(ax, run: Mapping[str, Any], robots: Sequence[str], every: float) -> None:
    for robot in robots:
        track = run['tracks'][robot]
        ax.plot(track[:, 1], track[:, 2], lw=1.2, label=robot)
    times = _common_times(run, robots)
    for tm in np.arange(times[0], times[-1], every):
        at = np.array([[np.interp(tm, run['tracks'][r][:, 0], run['tracks'][r][:, k])
                        for k in (1, 2)] for r in robots])
        ax.plot(at[:, 0], at[:, 1], 'k-', lw=0.6, alpha=0.7)
    source, arena = run['source'], run['arena']
    ax.plot(source[0], source[1], 'ks', ms=6, label='source')
    ax.set_xlim(arena[0][0], arena[1][0])
    ax.set_ylim(arena[0][1], arena[1][1])
    ax.set_xlabel('x (upwind) [m]')
    ax.set_ylabel('y (crosswind) [m]')
    ax.set_aspect('equal')


def scenario_plots(out_dir: pathlib.Path, runs: Mapping[str, pathlib.Path],
                   rows: Optional[Mapping[str, Mapping[str, Any]]] = None
                   ) -> List[pathlib.Path]:
    """Write the scenario figures from their tracks files; return the paths written.

    ``runs``: name -> tracks file of ``wide_plume`` (Fig 18.3, with ``wide_plume_standard``
    for the span comparison), ``plume_finding`` (19.1), ``source_declaration`` (19.2),
    ``windless`` and ``windless_still`` (Fig 19.1); ``rows``: name -> the run's sweep row
    (alpha, eps for the titles).
    """
    from plume_bringup.evaluation import metrics as em
    plt = _pyplot()
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    standard = _load(runs.get('wide_plume_standard'))
    for name, path in runs.items():
        run = _load(path)
        if run is None or name == 'wide_plume_standard':
            continue
        robots = sorted(r for r, role in run['meta']['roles'].items() if role == 'tracer')
        times = _common_times(run, robots)
        centroid = _centroid(run, robots)
        fig, axes = plt.subplots(2, 1, figsize=(10, 7), gridspec_kw={'height_ratios': [2, 1]})
        world = _run_world(run['meta'], int(run['meta']['seed']), min(60.0, times[-1]))
        pos, width = world.filaments()
        if len(pos):
            axes[0].scatter(pos[:, 0], pos[:, 1], s=np.clip(width * 40, 0.5, 8),
                            c='tab:blue', alpha=0.15, lw=0)
        _tracks_axes(axes[0], run, robots, 35.0 if name == 'wide_plume' else 40.0)
        source = run['source']
        stop = float(run['meta']['end'].get('stop_distance', 0.1))
        alpha = 100.0 * em.distance_overhead(
            centroid[:int(np.argmax(centroid[:, 0] >= source[0] - stop)) + 1]
            if np.any(centroid[:, 0] >= source[0] - stop) else centroid)
        reached = bool(np.any(centroid[:, 0] >= source[0] - stop))
        eps = em.crosswind_error(centroid[-1, 1], source[1])
        row = (rows or {}).get(name) or {}
        if row.get('eps_m') not in (None, ''):
            eps = float(row['eps_m'])
        title = f'{name}: alpha = {alpha:.2f} %, epsilon = {eps:.3f} m, reached = {reached}'
        lead = robots[len(robots) // 2]
        log = run['tracer'].get(lead)
        t = log[:, 0] if log is not None else None
        if name == 'wide_plume':
            for res, label in ((run, 'wide plume, gamma = 1e-3 m^2 per step'),
                               (standard, 'standard plume, gamma = 4e-7 m^2 per step')):
                if res is None:
                    continue
                c = _centroid(res, robots)
                moving = _common_times(res, robots) >= 15.0
                axes[1].plot(c[moving, 0], _span(res, robots)[moving], label=label)
            axes[1].set_xlabel('centroid x (upwind) [m]')
            axes[1].set_ylabel('formation span [m]')
            mids = []
            for res in (run, standard):
                if res is None:
                    continue
                c = _centroid(res, robots)
                mask = (c[:, 0] > 7) & (c[:, 0] < 12)
                mids.append(float(np.median(_span(res, robots)[mask])) if mask.any()
                            else math.nan)
            if len(mids) == 2:
                title += (f'\nmedian span 7-12 m: wide {mids[0]:.2f} m vs standard '
                          f'{mids[1]:.2f} m')
            t = None
        elif name == 'plume_finding' and log is not None:
            modes = log[:, 1].astype(int)
            axes[1].plot(t, modes, drawstyle='steps-post')
            present = sorted(set(modes.tolist()))
            axes[1].set_yticks(present)
            axes[1].set_yticklabels([MODE_NAMES.get(m, str(m)) for m in present])
            switch = t[np.argmax(modes == 2)] if np.any(modes == 2) else math.nan
            title += f', tracing from t = {switch:.0f} s'
        elif name == 'source_declaration' and log is not None:
            axes[1].plot(t, log[:, 7], label=f'{lead} max-filtered odour')
            axes[1].set_ylabel('odour (sensor units)')
            declared = t[np.argmax(log[:, 1] == MODE_SOURCE_DECLARED)] \
                if np.any(log[:, 1] == MODE_SOURCE_DECLARED) else math.nan
            if row.get('reason') == 'source declared':      # the run ends at the declaration
                declared = float(row['sim_time'])
            final = centroid[-1]
            title += (f'\ndeclared at t = {declared:.0f} s, centroid '
                      f'{final[0] - source[0]:+.2f} m upwind of the source')
            axes[0].plot(final[0], final[1], 'r*', ms=12, label='declared')
        elif log is not None:
            axes[1].plot(t, log[:, 5], label='omega (centre robot)')
            axes[1].set_ylabel('omega [rad/s]')
        if t is not None:
            axes[1].set_xlabel('t [s]')
        if axes[1].get_legend_handles_labels()[0]:
            axes[1].legend(loc='best', fontsize=8)
        axes[0].legend(loc='upper left', fontsize=7, ncol=3)
        axes[0].set_title(title, fontsize=9)
        fig.tight_layout()
        target = out_dir / f'{name}.png'
        fig.savefig(target, dpi=110)
        plt.close(fig)
        written.append(target)
    return written


def _leader_names(run: Mapping[str, Any]) -> List[str]:
    roles = run['meta']['roles']
    return sorted(r for r, role in roles.items() if role in ('leader', 'marine_leader'))


def _follower_name(run: Mapping[str, Any]) -> str:
    return next(r for r, role in run['meta']['roles'].items() if role == 'follower')


def _marine_trajectories(ax, run: Mapping[str, Any], every: float = 40.0) -> None:
    leaders = _leader_names(run)
    follower = _follower_name(run)
    names = [*leaders, follower]
    colours = ['tab:blue', 'tab:cyan', 'tab:red']
    labels = ['leader A', 'leader B', 'follower']
    tracks = run['tracks']
    t = tracks[follower][:, 0]
    for name, colour, label in zip(names, colours, labels):
        ax.plot(tracks[name][:, 1], tracks[name][:, 2], color=colour, lw=1.0, label=label)
    for tm in np.arange(0.0, t[-1], every):
        at = np.array([[np.interp(tm, tracks[n][:, 0], tracks[n][:, k]) for k in (1, 2)]
                       for n in names])
        ax.plot(*at.T, 'o', color='0.3', ms=3)
        loop = np.vstack([at, at[:1]])
        ax.plot(loop[:, 0], loop[:, 1], color='0.6', lw=0.5)
    ax.set_aspect('equal')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.legend(loc='best', fontsize=7)


def _true_errors(run: Mapping[str, Any]) -> Dict[str, np.ndarray]:
    """The follower's true errors on its own time base (range formation: eps, delta)."""
    from plume_bringup.evaluation import metrics as em
    leaders = _leader_names(run)
    follower = _follower_name(run)
    track = run['tracks'][follower]
    times = track[:, 0]
    pos = [em.resample(times, run['tracks'][n]) for n in leaders]
    status = run['follower'].get(follower)
    desired = 13.0
    if status is not None and np.isfinite(status[:, 7]).any():
        ok = np.isfinite(status[:, 7])
        desired = np.interp(times, status[ok, 0], status[ok, 7])
    errors = em.follower_errors(times, pos[0], pos[1], track[:, 1:4], desired)
    errors['t'] = times
    return errors


def follower_plots(out_dir: pathlib.Path, runs: Mapping[str, pathlib.Path],
                   table: Sequence[Mapping[str, Any]]) -> List[pathlib.Path]:
    """Write the follower's figures; return the paths written.

    ``runs``: ``full`` (Fig 12.2), ``full_loss`` (Fig 12.4-like, 20 % loss, compensated),
    ``sideways`` (Fig 13.1) and ``unicycle`` (the 12.1 vehicles with modem ranges) tracks
    files; ``table``: the ``follower.csv`` rows (the loss sweep figure).
    """
    plt = _pyplot()
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: List[pathlib.Path] = []

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(out_dir / name, dpi=120)
        plt.close(fig)
        written.append(out_dir / name)

    for key, name, title_a, title_b, labels in (
            ('full', 'fig12_2_full.png', 'Fig 12.2a (full, MEDUSA, acoustic): trajectories',
             'Fig 12.2b: common- and differential-mode errors', (r'$\epsilon$', r'$\delta$')),
            ('unicycle', 'fig12_1_unicycle.png',
             'The 12.1 vehicles (unicycles) with modem ranges every 2 s: trajectories',
             'distances to the leaders', None),
            ('sideways', 'fig13_1_sideways.png',
             'Fig 13.1-like: follower right of two in-line leaders',
             'along- and cross-track errors (13.1-13.2), follower estimates',
             (r'$p_\epsilon$', r'$p_\delta$'))):
        run = _load(runs.get(key))
        if run is None:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
        _marine_trajectories(axes[0], run)
        axes[0].set_title(title_a, fontsize=9)
        if key == 'unicycle':
            errors = _true_errors(run)
            axes[1].plot(errors['t'], errors['z_a'], label='$z_2$ (A)')
            axes[1].plot(errors['t'], errors['z_b'], label='$z_3$ (B)')
            axes[1].axhline(13.0, color='k', lw=0.5)
            axes[1].set_ylabel('range (m)')
        else:
            if key == 'sideways':
                status = run['follower'][_follower_name(run)]
                t, eps, delta = status[:, 0], status[:, 1], status[:, 2]
            else:
                errors = _true_errors(run)
                t, eps, delta = errors['t'], errors['eps'], errors['delta']
            axes[1].plot(t, eps, label=labels[0])
            axes[1].plot(t, delta, label=labels[1])
            axes[1].axhline(0.0, color='k', lw=0.5)
            axes[1].set_ylabel('error (m)')
        axes[1].set_xlabel('t (s)')
        axes[1].set_title(title_b, fontsize=9)
        axes[1].legend()
        save(fig, name)
    run = _load(runs.get('full_loss'))
    if run is not None:
        follower = _follower_name(run)
        leaders = _leader_names(run)
        errors = _true_errors(run)
        status = run['follower'][follower]
        fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        axes[0].plot(errors['t'], errors['z_a'], 'b-', lw=1, label='$z_2$ true')
        axes[0].plot(status[:, 0], status[:, 3], 'b--', lw=1, label=r'$\hat z_2$ (KF)')
        axes[0].plot(errors['t'], errors['z_b'], 'g-', lw=1, label='$z_3$ true')
        axes[0].plot(status[:, 0], status[:, 4], 'g--', lw=1, label=r'$\hat z_3$ (KF)')
        ranges = run['ranges'].get(follower)
        if ranges is not None and len(ranges):
            for index, colour in ((0, 'b'), (1, 'g')):
                pts = ranges[ranges[:, 1] == index]
                axes[0].plot(pts[:, 0], pts[:, 2], '.', color=colour, ms=3)
        axes[0].set_ylabel('range (m)')
        axes[0].set_title('Fig 12.4a-like (20 % loss, compensated): true vs estimated ranges'
                          ' (dots: acoustic ranges received)', fontsize=9)
        axes[0].legend(fontsize=7, ncol=2)
        track = run['tracks'][follower]
        speed = np.hypot(np.gradient(track[:, 1], track[:, 0]),
                         np.gradient(track[:, 2], track[:, 0]))
        axes[1].plot(track[:, 0], speed, 'k-', lw=1, label='v (m/s)')
        axes[1].plot(track[:, 0], np.unwrap(track[:, 4]), 'r-', lw=1, label=r'$\psi$ follower')
        for name, style, label in zip(leaders, ('b:', 'g:'), (r'$\psi_2$', r'$\psi_3$')):
            lt = run['tracks'][name]
            axes[1].plot(lt[:, 0], np.unwrap(lt[:, 4]), style, lw=1, label=label)
        axes[1].plot(status[:, 0], np.unwrap(status[:, 6]), 'm--', lw=0.8,
                     label=r'$\psi$ commanded')
        axes[1].set_xlabel('t (s)')
        axes[1].set_ylabel('speed (m/s) / heading (rad)')
        axes[1].set_title('Fig 12.4b-like: follower speed and heading, leader headings',
                          fontsize=9)
        axes[1].legend(fontsize=7, ncol=3)
        save(fig, 'fig12_4_estimates.png')
    sweep = [r for r in table if r['scenario'] in ('full', 'full_compensated')]
    if sweep:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for label, marker in (('full', 'o-'), ('full_compensated', 's-')):
            rs = sorted((r for r in sweep if r['scenario'] == label),
                        key=lambda r: float(r['loss_rate']))
            loss = [100 * float(r['loss_rate']) for r in rs]
            axes[0].plot(loss, [float(r['in_formation_fraction']) for r in rs], marker,
                         label=label)
            axes[1].plot(loss, [float(r['delta_straight_p95_m']) for r in rs], marker,
                         label=label)
        axes[0].set_xlabel('per-reception acoustic loss (%)')
        axes[0].set_ylabel('in-formation fraction')
        axes[1].set_xlabel('per-reception acoustic loss (%)')
        axes[1].set_ylabel(r'$|\delta|$ p95 on straight legs (m)')
        axes[0].legend()
        axes[1].legend()
        save(fig, 'loss_sweep.png')
    return written


def part_v_plot(path: pathlib.Path, variant: str, runs: Sequence[pathlib.Path],
                rows: Sequence[Mapping[str, Any]] = ()) -> Optional[pathlib.Path]:
    """Fig 25.3-like: one panel per start, leaders and follower over the salinity field."""
    loaded = [r for r in (_load(p) for p in runs) if r is not None]
    if not loaded:
        return None
    plt = _pyplot()
    by_mission = {r.get('mission'): r for r in rows}
    fig, axes = plt.subplots(1, len(loaded), figsize=(5 * len(loaded), 3.2), squeeze=False)
    for ax, run in zip(axes[0], loaded):
        world = _run_world(run['meta'], int(run['meta']['seed']), 0.0)
        lo, hi = np.asarray(run['arena'], float)
        xs = np.linspace(lo[0], hi[0], 109)
        ys = np.linspace(lo[1], hi[1], 41)
        grid = np.array([[x, y, 0.0] for y in ys for x in xs])
        field = world.salinity(grid).reshape(len(ys), len(xs))
        ax.contourf(xs, ys, field, levels=20, cmap='Blues_r')
        tracks = run['tracks']
        for name in _leader_names(run):
            ax.plot(tracks[name][:, 1], tracks[name][:, 2], color='red', lw=1)
        follower = _follower_name(run)
        ax.plot(tracks[follower][:, 1], tracks[follower][:, 2], color='green', lw=1)
        ax.plot(*run['source'][:2], 'k*', ms=8)
        row = by_mission.get(run['meta']['mission']) or {}
        behind = row.get('follower_following_fraction')
        text = f', behind {100 * float(behind):.0f} %' if behind not in (None, '') else ''
        start_y = float(np.mean([tracks[n][0, 2] for n in _leader_names(run)]))
        ax.set_title(f"{run['meta']['mission']}: start offset "
                     f"{start_y - float(run['source'][1]):+.0f} m{text}", fontsize=9)
        ax.set_aspect('equal')
        ax.set_xlabel('x (m)')
    axes[0][0].set_ylabel('y (m)')
    fig.suptitle(f'Fig 25.3-like ({variant}): leaders red, follower green, salinity field')
    fig.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------- fidelity figures
# The thesis figures that plume_bringup.fidelity draws from graph runs (plume-launch bags):
# each function writes one PNG and returns the numbers the fidelity page compares with the
# thesis (a dict of plain floats, strings and lists, kept in a JSON next to the PNG).
STATUS_FIELDS = ('mode', 'mean_left', 'mean_centre', 'mean_right', 'mean_front', 'mean_back',
                 'mean_top', 'mean_bottom', 'wind_direction', 'wind_direction_map',
                 'max_filtered_odour', 'linear_velocity', 'angular_velocity',
                 'crosswind_scale', 'vertical_scale', 'heading_reference')
FOLLOWER_FIELDS = ('max_filtered_odour', 'commanded_speed', 'commanded_heading',
                   'commanded_depth', 'desired_range')
MODE_PARKED = 0  # TracerStatus.MODE_PARKED: waiting for the first non-zero odour reading


def _series(rows: Sequence[Sequence[float]], names: Sequence[str]) -> Dict[str, np.ndarray]:
    array = np.array(rows, float) if rows else np.empty((0, len(names)))
    return {name: array[:, k] for k, name in enumerate(names)}


def read_signals(run_dir) -> Dict[str, Any]:
    """Read one graph run's recording into per-robot series for the thesis figures.

    Parameters
    ----------
    run_dir : path
        A ``plume-launch`` run directory (with ``bag/`` and ``mission.yaml``).

    Returns
    -------
    dict
        ``odom`` (robot -> ``t, x, y, z, yaw``), ``flow`` (robot -> ``t, vx, vy``: the true
        flow at the robot, map frame), ``status`` (robot -> the tracer status fields of
        :data:`STATUS_FIELDS`), ``follower`` (robot -> :data:`FOLLOWER_FIELDS`), ``odour``
        (robot -> ``t, raw, value``), ``wind`` (robot -> ``t, direction``), each a dict of
        arrays with ``t`` in sim seconds; ``source`` (x, y, z), ``arena`` (min, max),
        ``roles`` (robot -> role), ``mission`` (the resolved mission mapping) and ``run``.
    """
    import yaml
    from rosbags.highlevel import AnyReader
    from plume_bringup.bagfiles import segment_paths
    from plume_common.angles import yaw_from_quaternion
    run_dir = pathlib.Path(run_dir)
    bag = run_dir / 'bag' if (run_dir / 'bag').is_dir() else run_dir
    if not (run_dir / 'mission.yaml').exists() and (run_dir.parent / 'mission.yaml').exists():
        run_dir = run_dir.parent
    mission = (yaml.safe_load((run_dir / 'mission.yaml').read_text()) or {}).get('mission', {})
    rows: Dict[str, Dict[str, list]] = {k: {} for k in
                                        ('odom', 'flow', 'status', 'follower', 'odour', 'wind')}
    info = None
    suffixes = {'/ground_truth/odom': 'odom', '/ground_truth/flow': 'flow',
                '/tracer/status': 'status', '/follower/status': 'follower', '/odour': 'odour',
                '/wind': 'wind'}
    with AnyReader(segment_paths(bag)) as reader:
        wanted = [c for c in reader.connections
                  if c.topic == '/world/info' or (c.topic.endswith(tuple(suffixes)) and
                                                  not c.topic.endswith('/ground_truth/odour'))]
        for connection, stamp, raw in reader.messages(connections=wanted):
            topic = connection.topic
            msg = reader.deserialize(raw, connection.msgtype)
            if topic == '/world/info':
                info = msg
                continue
            robot = topic.strip('/').split('/')[0]
            kind = next(v for k, v in suffixes.items() if topic.endswith(k))
            t = stamp * 1e-9
            if kind == 'odom':
                p = msg.pose.pose.position
                row = (t, p.x, p.y, p.z, yaw_from_quaternion(msg.pose.pose.orientation))
            elif kind == 'flow':
                row = (t, msg.vector.x, msg.vector.y)
            elif kind == 'status':
                row = (t, *[float(getattr(msg, f)) for f in STATUS_FIELDS])
            elif kind == 'follower':
                row = (t, *[float(getattr(msg, f)) for f in FOLLOWER_FIELDS])
            elif kind == 'odour':
                row = (t, msg.raw, msg.value)
            else:
                row = (t, msg.direction)
            rows[kind].setdefault(robot, []).append(row)
    names = {'odom': ('t', 'x', 'y', 'z', 'yaw'), 'flow': ('t', 'vx', 'vy'),
             'status': ('t', *STATUS_FIELDS), 'follower': ('t', *FOLLOWER_FIELDS),
             'odour': ('t', 'raw', 'value'), 'wind': ('t', 'direction')}
    out: Dict[str, Any] = {kind: {robot: _series(r, names[kind]) for robot, r in per.items()}
                           for kind, per in rows.items()}
    out['roles'] = {r['name']: r.get('role', '') for r in mission.get('robots', [])}
    out['mission'] = mission
    out['run'] = str(run_dir)
    if info is not None:
        out['source'] = (info.source_position.x, info.source_position.y,
                         info.source_position.z)
        out['arena'] = ((info.arena_min.x, info.arena_min.y, info.arena_min.z),
                        (info.arena_max.x, info.arena_max.y, info.arena_max.z))
    return out


def _mission_parameters(signals: Mapping[str, Any]) -> Dict[str, Any]:
    """Return the tracer parameters the mission's parameter files give every robot."""
    import yaml
    merged: Dict[str, Any] = {}
    for name in signals['mission'].get('params', []):
        path = pathlib.Path(name)
        if path.exists():
            doc = yaml.safe_load(path.read_text()) or {}
            merged.update((doc.get('/**') or {}).get('ros__parameters') or {})
    return merged


def _at(series: Mapping[str, np.ndarray], key: str, times: np.ndarray) -> np.ndarray:
    return np.interp(times, series['t'], series[key])


def _moving_from(signals: Mapping[str, Any], robot: str) -> float:
    """Sim time of the robot's first status out of the parked mode (nan if never)."""
    status = signals['status'].get(robot)
    if status is None or not len(status['t']):
        return math.nan
    moving = status['mode'] != MODE_PARKED
    return float(status['t'][np.argmax(moving)]) if moving.any() else math.nan


def _mission_edges(signals: Mapping[str, Any]) -> List[tuple]:
    """Return the formation graph's edges of the run's mission (none without a formation)."""
    import yaml
    name = signals['mission'].get('formation')
    if not name or not pathlib.Path(name).exists():
        return []
    spec = yaml.safe_load(pathlib.Path(name).read_text()) or {}
    return [tuple(e) for e in spec.get('formation', spec).get('edges', [])]


def _draw_tracks(ax, signals: Mapping[str, Any], robots: Sequence[str], every: float,
                 colours: Optional[Mapping[str, str]] = None, label: str = '') -> None:
    odom = signals['odom']
    for robot in robots:
        track = odom[robot]
        colour = (colours or {}).get(robot)
        ax.plot(track['x'], track['y'], lw=1.1, color=colour,
                label=f'{label}{robot}' if label or colours is None else None)
    t0 = max(odom[r]['t'][0] for r in robots)
    t1 = min(odom[r]['t'][-1] for r in robots)
    edges = [(a, b) for a, b in _mission_edges(signals) if a in robots and b in robots]
    for tm in np.arange(t0, t1 + 1e-9, every):
        at = {r: [np.interp(tm, odom[r]['t'], odom[r][k]) for k in ('x', 'y')]
              for r in robots}
        if not edges:                      # no formation graph: join them crosswind
            points = np.array(sorted(at.values(), key=lambda p: p[1]))
            ax.plot(points[:, 0], points[:, 1], 'k-', lw=0.6, alpha=0.7)
        for a, b in edges:
            ax.plot([at[a][0], at[b][0]], [at[a][1], at[b][1]], 'k-', lw=0.6, alpha=0.7)
        points = np.array(list(at.values()))
        ax.plot(points[:, 0], points[:, 1], 'ko', ms=2)
    if 'source' in signals:
        ax.plot(signals['source'][0], signals['source'][1], 'ks', ms=6)


def _track_axes(ax, signals: Mapping[str, Any]) -> None:
    if 'arena' in signals:
        lo, hi = signals['arena']
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel('x (upwind) [m]')
    ax.set_ylabel('y (crosswind) [m]')
    ax.set_aspect('equal')


def _save(fig, path) -> pathlib.Path:
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path


def _centroid_xy(signals: Mapping[str, Any], robots: Sequence[str]) -> np.ndarray:
    odom = signals['odom']
    times = odom[robots[0]]['t']
    xy = np.mean([np.column_stack([np.interp(times, odom[r]['t'], odom[r][k])
                                   for k in ('x', 'y')]) for r in robots], axis=0)
    return np.column_stack([times, xy])


def _crosswind_span(signals: Mapping[str, Any], robots: Sequence[str],
                    times: np.ndarray) -> np.ndarray:
    odom = signals['odom']
    y = np.array([np.interp(times, odom[r]['t'], odom[r]['y']) for r in robots])
    return y.max(axis=0) - y.min(axis=0)


def _tracers(signals: Mapping[str, Any]) -> List[str]:
    return [r for r, role in signals['roles'].items()
            if role == 'tracer' and r in signals['odom']]


def _team_numbers(signals: Mapping[str, Any], robots: Sequence[str]) -> Dict[str, float]:
    """Distance overhead alpha (%) and final crosswind error eps (m) of the centroid (18.2.2)."""
    from plume_bringup.evaluation import metrics as em
    c = _centroid_xy(signals, robots)
    starts = [t for t in (_moving_from(signals, r) for r in robots) if not math.isnan(t)]
    if starts:
        c = c[c[:, 0] >= min(starts)]
    source = signals['source']
    stop = float((signals['mission'].get('end') or {}).get('stop_distance', 0.1))
    reached = np.flatnonzero(c[:, 1] >= source[0] - stop)
    part = c[:reached[0] + 1] if len(reached) else c
    return {'alpha_pct': 100.0 * float(em.distance_overhead(part[:, 1:3])),
            'eps_m': float(abs(part[-1, 2] - source[1])), 'reached': bool(len(reached)),
            'end_t_s': float(part[-1, 0])}


def fig_line_tracks(signals: Mapping[str, Any], path, title: str, every: float = 35.0
                    ) -> Dict[str, Any]:
    """Fig 18.3-like: a crosswind line's tracks, its outline every ``every`` s, its span.

    Returns the team numbers (:func:`_team_numbers`) and the median crosswind span over the
    first and last thirds of the way (m), the span's widening factor.
    """
    plt = _pyplot()
    robots = sorted(_tracers(signals))
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), gridspec_kw={'height_ratios': [2, 1]})
    _draw_tracks(axes[0], signals, robots, every)
    _track_axes(axes[0], signals)
    c = _centroid_xy(signals, robots)
    span = _crosswind_span(signals, robots, c[:, 0])
    start = _moving_from(signals, robots[len(robots) // 2])
    moving = c[:, 0] >= (start if not math.isnan(start) else 0.0)
    x0, x1 = c[moving, 1][0], c[moving, 1][-1]
    third = (x1 - x0) / 3.0
    early = moving & (c[:, 1] <= x0 + third)
    late = moving & (c[:, 1] >= x1 - third)
    axes[1].plot(c[moving, 1], span[moving], 'k-', lw=1)
    axes[1].set_xlabel('centroid x (upwind) [m]')
    axes[1].set_ylabel('crosswind span [m]')
    numbers = dict(_team_numbers(signals, robots))
    numbers['span_start_m'] = float(span[moving][0])
    numbers['span_first_third_m'] = float(np.median(span[early]))
    numbers['span_last_third_m'] = float(np.median(span[late]))
    numbers['span_max_m'] = float(np.max(span[moving]))
    axes[0].legend(loc='upper left', fontsize=7)
    axes[0].set_title(f"{title}\nalpha {numbers['alpha_pct']:.2f} %, eps "
                      f"{numbers['eps_m']:.3f} m; span {numbers['span_first_third_m']:.2f} m "
                      f"(first third) -> {numbers['span_max_m']:.2f} m (max)", fontsize=9)
    _save(fig, path)
    return numbers


def fig_control_outputs(signals: Mapping[str, Any], path, robot: str) -> Dict[str, Any]:
    """Fig 18.4-like: the centre robot's commanded v and omega over time.

    The tracer publishes v in m/s and omega in rad/s (17.12-17.13); divided by the mission's
    ``linear_gain`` and ``angular_gain`` they are the thesis's dimensionless outputs. Returns
    the parked time (s), the mean and the relative spread (sd / mean) of dimensionless v, and
    the sd of dimensionless omega, both after the robot starts moving.
    """
    plt = _pyplot()
    status = signals['status'][robot]
    params = _mission_parameters(signals)
    kv = float(params.get('linear_gain', 1.0))
    kw = float(params.get('angular_gain', 1.0))
    t = status['t']
    v, w = status['linear_velocity'] / kv, status['angular_velocity'] / kw
    start = _moving_from(signals, robot)
    moving = t >= start + 5.0
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    axes[0].plot(t, v, 'k-', lw=0.6)
    axes[0].set_ylabel(f'v / {kv:g} m/s')
    axes[1].plot(t, w, 'k-', lw=0.6)
    axes[1].set_ylabel(f'omega / {kw:g} rad/s')
    axes[1].set_xlabel('t [s]')
    numbers = {'robot': robot, 'parked_s': start,
               'v_mean': float(np.mean(v[moving])),
               'v_rel_sd': float(np.std(v[moving]) / max(abs(np.mean(v[moving])), 1e-9)),
               'omega_sd': float(np.std(w[moving])),
               'v_sd': float(np.std(v[moving]))}
    axes[0].set_title(f"{robot}: control outputs (dimensionless); parked "
                      f"{numbers['parked_s']:.1f} s, v {numbers['v_mean']:.2f} "
                      f"+- {100 * numbers['v_rel_sd']:.0f} %, sd omega "
                      f"{numbers['omega_sd']:.3f}", fontsize=9)
    _save(fig, path)
    return numbers


def fig_wind_kalman(signals: Mapping[str, Any], path, robot: str) -> Dict[str, Any]:
    """Fig 18.5-like: measured wind direction z and the Kalman estimate theta (robot frame).

    Both are compared with the true wind-from direction in the robot frame (the world's flow
    at the robot and its yaw); returns their rms errors (deg).
    """
    plt = _pyplot()
    wind, status = signals['wind'][robot], signals['status'][robot]
    odom, flow = signals['odom'][robot], signals['flow'][robot]

    def truth(times):
        vx, vy = _at(flow, 'vx', times), _at(flow, 'vy', times)
        yaw = np.unwrap(odom['yaw'])
        return wrap_angles(np.arctan2(-vy, -vx) - np.interp(times, odom['t'], yaw))

    z_err = np.degrees(wrap_angles(wind['direction'] - truth(wind['t'])))
    moving = status['mode'] != MODE_PARKED
    th_err = np.degrees(wrap_angles(status['wind_direction'][moving] - truth(status['t'][moving])))
    fig, ax = plt.subplots(figsize=(9, 3.8))
    ax.plot(wind['t'], np.degrees(wind['direction']), '.', color='tab:red', ms=1,
            label='z (measured)')
    ax.plot(status['t'], np.degrees(status['wind_direction']), 'k-', lw=1,
            label='theta (Kalman)')
    ax.plot(wind['t'], np.degrees(truth(wind['t'])), 'b--', lw=0.8, label='true')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('wind from, robot frame [deg]')
    numbers = {'robot': robot, 'z_rms_deg': float(np.sqrt(np.mean(z_err ** 2))),
               'theta_rms_deg': float(np.sqrt(np.mean(th_err ** 2)))}
    ax.set_title(f"{robot}: wind z and Kalman theta; rms error against the true direction "
                 f"z {numbers['z_rms_deg']:.1f} deg, theta {numbers['theta_rms_deg']:.1f} deg",
                 fontsize=9)
    ax.legend(loc='upper right', fontsize=7)
    _save(fig, path)
    return numbers


def fig_odour_raw_filtered(signals: Mapping[str, Any], path, robots: Sequence[str],
                           labels: Sequence[str]) -> Dict[str, Any]:
    """Fig 18.6-like: raw (red) and max-filtered (black) odour of each robot, own scale.

    Returns per robot the mean raw reading, the fraction of raw samples at zero (the
    intermittency) and the raw coefficient of variation, after the robot starts moving.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(len(robots), 1, figsize=(9, 2.6 * len(robots)), sharex=True,
                             squeeze=False)
    numbers: Dict[str, Any] = {'robots': list(robots)}
    for ax, robot, label in zip(axes[:, 0], robots, labels):
        odour, status = signals['odour'][robot], signals['status'][robot]
        moving = odour['t'] >= _moving_from(signals, robot)
        raw = odour['value'][moving]
        ax.plot(odour['t'], odour['value'], '-', color='tab:red', lw=0.4, label='instant')
        ax.plot(status['t'], status['max_filtered_odour'], 'k-', lw=0.9, label='max filter')
        ax.set_ylabel(f'{label} ({robot})')
        numbers[robot] = {'raw_mean': float(np.mean(raw)),
                          'raw_zero_fraction': float(np.mean(raw <= 0.0)),
                          'raw_cv': float(np.std(raw) / max(np.mean(raw), 1e-12)),
                          'filtered_mean': float(np.nanmean(status['max_filtered_odour']))}
        ax.legend(loc='upper left', fontsize=7)
        ax.set_title(f"{label} ({robot}): mean {numbers[robot]['raw_mean']:.3g}, zero "
                     f"{100 * numbers[robot]['raw_zero_fraction']:.0f} % of samples, cv "
                     f"{numbers[robot]['raw_cv']:.2f}", fontsize=9)
    axes[-1, 0].set_xlabel('t [s]')
    _save(fig, path)
    return numbers


def fig_left_mean(signals: Mapping[str, Any], path, left: Sequence[str], reader: str,
                  window: float = 60.0) -> Dict[str, Any]:
    """Fig 18.7-like: the two left robots' max-filtered odour and the c_l a robot uses.

    ``window`` s from the start of tracing. Returns the median relative difference between
    ``reader``'s c_l and the mean of the two robots' own max-filtered readings, and the
    coefficients of variation of each reading and of c_l over the window.
    """
    plt = _pyplot()
    start = _moving_from(signals, reader)
    t_ref = signals['status'][reader]['t']
    keep = (t_ref >= start) & (t_ref <= start + window)
    t = t_ref[keep]
    fig, ax = plt.subplots(figsize=(9, 3.8))
    own = []
    numbers: Dict[str, Any] = {'left': list(left), 'reader': reader, 'window_s': window}
    for robot, style in zip(left, ('r-', 'b-')):
        values = _at(signals['status'][robot], 'max_filtered_odour', t)
        own.append(values)
        ax.plot(t, values, style, lw=0.8, label=f'{robot} max-filtered')
        numbers[f'{robot}_cv'] = float(np.std(values) / max(np.mean(values), 1e-12))
    c_l = signals['status'][reader]['mean_left'][keep]
    ax.plot(t, c_l, 'k-', lw=1.4, label=f'c_l used by {reader}')
    mean_own = np.mean(own, axis=0)
    ok = mean_own > 0
    numbers['c_l_rel_diff_median'] = float(np.median(np.abs(c_l[ok] - mean_own[ok])
                                                     / mean_own[ok])) if ok.any() else math.nan
    numbers['c_l_cv'] = float(np.std(c_l) / max(np.mean(c_l), 1e-12))
    ax.set_xlabel('t [s]')
    ax.set_ylabel('odour (sensor units)')
    ax.set_title(f"c_l against the mean of {', '.join(left)}: median relative difference "
                 f"{100 * numbers['c_l_rel_diff_median']:.1f} %; cv c_l "
                 f"{numbers['c_l_cv']:.2f}", fontsize=9)
    ax.legend(loc='upper left', fontsize=7)
    _save(fig, path)
    return numbers


def fig_rectangle_tracks(signals: Mapping[str, Any], path, front: Sequence[str],
                         every: float = 35.0, tolerance: float = 0.1) -> Dict[str, Any]:
    """Fig 18.8-like: a rectangle's tracks, front robots blue and back robots red.

    Returns the team numbers and the time (s after leaving the parked mode) from which the
    centroid stays within ``tolerance`` m of the source's crosswind position.
    """
    plt = _pyplot()
    robots = sorted(_tracers(signals))
    colours = {r: ('tab:blue' if r in front else 'tab:red') for r in robots}
    fig, ax = plt.subplots(figsize=(10, 4.2))
    _draw_tracks(ax, signals, robots, every, colours)
    _track_axes(ax, signals)
    numbers = dict(_team_numbers(signals, robots))
    c = _centroid_xy(signals, robots)
    start = min(_moving_from(signals, r) for r in robots)
    off = np.abs(c[:, 2] - signals['source'][1]) > tolerance
    after = c[:, 0] >= start
    last_off = c[after & off, 0]
    numbers['centred_after_s'] = float((last_off[-1] if len(last_off) else start) - start)
    numbers['start_offset_m'] = float(c[after][0, 2] - signals['source'][1])
    ax.set_title(f"front {', '.join(front)} blue, back red; alpha {numbers['alpha_pct']:.2f} "
                 f"%, eps {numbers['eps_m']:.3f} m; centroid within {tolerance} m of the "
                 f"axis {numbers['centred_after_s']:.0f} s after the start", fontsize=9)
    _save(fig, path)
    return numbers


def fig_tracks_panels(runs: Sequence[tuple], path, every: float = 40.0,
                      suptitle: str = '') -> Dict[str, Any]:
    """Figs 18.10/18.14/19.1-like: one panel of tracks per run, outline every ``every`` s.

    Returns per run label the team numbers and the crosswind span at the start of tracing
    and at the end (m).
    """
    plt = _pyplot()
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 3.3 * len(runs)), squeeze=False)
    numbers: Dict[str, Any] = {}
    for ax, (label, signals) in zip(axes[:, 0], runs):
        robots = sorted(_tracers(signals))
        _draw_tracks(ax, signals, robots, every)
        _track_axes(ax, signals)
        row = dict(_team_numbers(signals, robots))
        c = _centroid_xy(signals, robots)
        span = _crosswind_span(signals, robots, c[:, 0])
        start = min(_moving_from(signals, r) for r in robots)
        after = np.flatnonzero(c[:, 0] >= start + 20.0)
        end = np.flatnonzero(c[:, 0] <= row['end_t_s'])
        row['span_start_m'] = float(span[after[0]]) if len(after) else math.nan
        row['span_end_m'] = float(span[end[-1]]) if len(end) else math.nan
        lo_y = min(float(np.min(signals['odom'][r]['y'])) for r in robots)
        hi_y = max(float(np.max(signals['odom'][r]['y'])) for r in robots)
        row['y_range_m'] = [lo_y, hi_y]
        numbers[label] = row
        ax.set_title(f"{label}: alpha {row['alpha_pct']:.2f} %, eps {row['eps_m']:.3f} m, "
                     f"span {row['span_start_m']:.2f} -> {row['span_end_m']:.2f} m",
                     fontsize=9)
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    _save(fig, path)
    return numbers


def fig_formation_graphs(formations: Sequence[tuple], path
                         ) -> Dict[str, Any]:
    """Figs 18.9/18.13-like: each formation file's base positions and graph edges.

    Positions are (b_uw, b_cw) with upwind to the left as in the thesis's figures; edges are
    labelled with their base length (m). Returns per formation the robots and edge count.
    """
    import yaml
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(formations), figsize=(3.6 * len(formations), 3.4),
                             squeeze=False)
    numbers: Dict[str, Any] = {}
    for ax, (label, file) in zip(axes[0], formations):
        spec = yaml.safe_load(pathlib.Path(file).read_text())['formation']
        pos = {r: (-float(u), float(c)) for r, u, c in
               zip(spec['robots'], spec['upwind_bias'], spec['crosswind_bias'])}
        for a, b in spec.get('edges', []):
            (xa, ya), (xb, yb) = pos[a], pos[b]
            ax.plot([xa, xb], [ya, yb], 'k-', lw=0.8)
            ax.text((xa + xb) / 2, (ya + yb) / 2, f'{math.hypot(xa - xb, ya - yb):.2f}',
                    fontsize=7, color='tab:blue')
        for robot, (x, y) in pos.items():
            ax.plot(x, y, 'o', color='tab:red', ms=9)
            ax.text(x, y + 0.06, robot, fontsize=8, ha='center')
        ax.set_title(label, fontsize=9)
        ax.set_aspect('equal')
        xs, ys = [p[0] for p in pos.values()], [p[1] for p in pos.values()]
        ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)
        ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
        ax.set_xlabel('-b_uw [m] (upwind to the left)')
        numbers[label] = {'robots': len(pos), 'edges': len(spec.get('edges', []))}
    axes[0][0].set_ylabel('b_cw [m]')
    _save(fig, path)
    return numbers


def fig_heights(runs: Sequence[tuple], path, flyer: str,
                detect_threshold: float) -> Dict[str, Any]:
    """Fig 20.1-like: top view of every robot and side view of the flyer, per source height.

    Returns per height the centroid's final crosswind offset from the source (m), the
    largest reading of any robot (sensor units), whether it exceeds ``detect_threshold``
    and the flyer's final height (m).
    """
    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(10, 7))
    numbers: Dict[str, Any] = {}
    colours = ['tab:blue', 'tab:orange', 'tab:green', 'tab:red', 'tab:purple']
    for (height, signals), colour in zip(runs, colours):
        robots = sorted(_tracers(signals))
        ground = [r for r in robots if r != flyer]
        for r in robots:
            track = signals['odom'][r]
            axes[0].plot(track['x'], track['y'], color=colour, lw=0.9,
                         label=f'h = {height:g} m' if r == robots[0] else None)
        ft = signals['odom'][flyer]
        axes[1].plot(ft['x'], ft['z'], color=colour, lw=1.2, label=f'h = {height:g} m')
        source = signals['source']
        axes[0].plot(source[0], source[1], 's', color=colour, ms=6)
        axes[1].plot(source[0], source[2], 's', color=colour, ms=6)
        team = _team_numbers(signals, ground)
        peak = max(float(np.max(signals['odour'][r]['value'])) for r in robots
                   if r in signals['odour'])
        numbers[f'{height:g}'] = {'final_offset_m': team['eps_m'], 'peak_reading': peak,
                                  'detected': bool(peak > detect_threshold),
                                  'flyer_final_z_m': float(ft['z'][-1]),
                                  'flyer_max_z_m': float(np.max(ft['z']))}
    _track_axes(axes[0], runs[0][1])
    axes[0].set_title('Fig 20.1-like: top view, all robots (squares: sources)', fontsize=9)
    axes[1].set_xlabel('x (upwind) [m]')
    axes[1].set_ylabel('z [m]')
    axes[1].set_title(f'side view of the flyer {flyer}', fontsize=9)
    axes[0].legend(loc='upper left', fontsize=7)
    axes[1].legend(loc='upper left', fontsize=7)
    _save(fig, path)
    return numbers


def tracer_3d_views(path, runs: Mapping[str, pathlib.Path], height: float,
                    every: float = 30.0) -> pathlib.Path:
    """Fig 20.1-like top and side views of full-3D runs (beyond the thesis), one column each.

    ``runs``: formation label -> tracks file (:func:`plume_bringup.sweep.save_tracks`) of the
    same seed and source height ``height`` (m). Top: every robot in x-y with the formation's
    crosswind line every ``every`` s; bottom: every flyer in x-z. Squares: the source.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(2, len(runs), figsize=(6.5 * len(runs), 6.5), squeeze=False)
    for col, (label, tracks_file) in enumerate(runs.items()):
        run = _load(tracks_file)
        platforms = run['meta'].get('platforms', {})
        robots = [r for r in sorted(run['tracks']) if run['meta']['roles'].get(r) == 'tracer']
        flyers = [r for r in robots if platforms.get(r) == 'flyer']
        top, side = axes[0][col], axes[1][col]
        _tracks_axes(top, run, robots, every)
        top.set_title(f'{label}: top view, h = {height:g} m', fontsize=9)
        top.legend(loc='upper left', fontsize=6, ncol=3)
        for r in flyers:
            track = run['tracks'][r]
            side.plot(track[:, 1], track[:, 3], lw=1.2, label=r)
        source = run['source']
        side.plot(source[0], source[2], 'ks', ms=6, label='source')
        x0 = min(float(run['tracks'][r][0, 1]) for r in robots) - 0.5
        top.set_xlim(x0, run['arena'][1][0])
        side.set_xlim(x0, run['arena'][1][0])
        side.set_ylim(run['arena'][0][2], run['arena'][1][2])
        side.set_xlabel('x (upwind) [m]')
        side.set_ylabel('z [m]')
        side.set_title(f'{label}: side view of the flyers', fontsize=9)
        side.legend(loc='upper left', fontsize=6, ncol=3)
    return _save(fig, path)


def fig_marine_odour(signals: Mapping[str, Any], path) -> Dict[str, Any]:
    """Fig 25.4-like: max-filtered readings of the follower (1) and the two leaders (2, 3).

    Returns each vehicle's mean reading over the first and the last third of the run.
    """
    plt = _pyplot()
    roles = signals['roles']
    leaders = sorted(r for r, role in roles.items() if role in ('leader', 'marine_leader'))
    follower = next(r for r, role in roles.items() if role == 'follower')
    fig, ax = plt.subplots(figsize=(9, 3.8))
    numbers: Dict[str, Any] = {'follower': follower, 'leaders': leaders}
    series = [(follower, signals['follower'][follower])]
    series += [(r, signals['status'][r]) for r in leaders]
    t_end = max(float(s['t'][-1]) for _, s in series)
    for k, (name, s) in enumerate(series, start=1):
        ax.plot(s['t'], s['max_filtered_odour'], lw=0.9, label=f'vehicle {k} ({name})')
        first = s['t'] <= t_end / 3.0
        last = s['t'] >= 2.0 * t_end / 3.0
        numbers[name] = {'first_third_mean': float(np.mean(s['max_filtered_odour'][first])),
                         'last_third_mean': float(np.mean(s['max_filtered_odour'][last]))}
    ax.set_xlabel('t [s]')
    ax.set_ylabel('max-filtered odour (sensor units)')
    ax.legend(loc='upper left', fontsize=7)
    ax.set_title('max-filtered readings: vehicle 1 follower, 2 and 3 leaders', fontsize=9)
    _save(fig, path)
    return numbers


def _speed_heading(track: Mapping[str, np.ndarray], period: float = 1.0) -> tuple:
    """Return times, speed (m/s, from the positions every ``period`` s) and heading (rad)."""
    t = np.arange(track['t'][0], track['t'][-1], period)
    _, first = np.unique(track['t'], return_index=True)
    x = np.interp(t, track['t'][first], track['x'][first])
    y = np.interp(t, track['t'][first], track['y'][first])
    yaw = np.interp(t, track['t'][first], np.unwrap(track['yaw'][first]))
    return t, np.hypot(np.gradient(x, t), np.gradient(y, t)), wrap_angles(yaw)


def fig_speed_heading(signals: Mapping[str, Any], path, names: Sequence[str], title: str,
                      settle: float = 50.0) -> Dict[str, Any]:
    """Figs 25.5/25.6-like: actual speed and heading of the named vehicles (ground truth).

    Heading (the vehicle's yaw) is drawn in degrees relative to the up-flow direction (against
    the mean true current at the vehicles, else from the start centroid to the source; the
    thesis draws compass headings with up-flow at 270 deg).
    Returns per vehicle the mean speed and its relative sd after ``settle`` s, the heading
    off up-flow (mean of the first and the last third, rms of the last third, deg), and for
    two leaders their separation at the start, at its largest and at the end (m).
    """
    plt = _pyplot()
    odom = signals['odom']
    source = np.asarray(signals['source'][:2], float)
    start = np.mean([[odom[n]['x'][0], odom[n]['y'][0]] for n in names], axis=0)
    up = math.atan2(source[1] - start[1], source[0] - start[0])
    flows = [signals['flow'][n] for n in names if n in signals.get('flow', {})]
    if flows:                                    # up-flow: against the mean true current
        up = math.atan2(-np.mean([f['vy'].mean() for f in flows]),
                        -np.mean([f['vx'].mean() for f in flows]))
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    numbers: Dict[str, Any] = {'upflow_yaw_deg': math.degrees(up)}
    for name in names:
        t, speed, heading = _speed_heading(odom[name])
        rel = np.degrees(wrap_angles(heading - up))
        axes[0].plot(t, speed, lw=0.8, label=name)
        axes[1].plot(t, rel, lw=0.8, label=name)
        keep = t >= settle
        third = t[-1] / 3.0
        numbers[name] = {'speed_mean': float(np.mean(speed[keep])),
                         'speed_rel_sd': float(np.std(speed[keep]) /
                                               max(np.mean(speed[keep]), 1e-9)),
                         'heading_first_third_deg': float(np.mean(rel[t <= third])),
                         'heading_last_third_deg': float(np.mean(rel[t >= 2 * third])),
                         'heading_last_third_rms_deg': float(np.sqrt(np.mean(
                             rel[t >= 2 * third] ** 2)))}
    if len(names) == 2:
        a, b = (odom[n] for n in names)
        t = a['t']
        sep = np.hypot(a['x'] - np.interp(t, b['t'], b['x']),
                       a['y'] - np.interp(t, b['t'], b['y']))
        numbers['separation_m'] = {'start': float(sep[0]), 'max': float(np.max(sep)),
                                   'end': float(sep[-1]),
                                   't_max_s': float(t[int(np.argmax(sep))])}
        axes[0].set_title(f"{title}; separation {sep[0]:.1f} -> {np.max(sep):.1f} (max) -> "
                          f"{sep[-1]:.1f} m (end)", fontsize=9)
    else:
        axes[0].set_title(title, fontsize=9)
    axes[0].set_ylabel('speed [m/s]')
    axes[1].set_ylabel('heading - up-flow [deg]')
    axes[1].set_xlabel('t [s]')
    for ax in axes:
        ax.legend(loc='upper right', fontsize=7)
        ax.grid(alpha=0.3)
    _save(fig, path)
    return numbers


def fig_mode_timeline(signals: Mapping[str, Any], path, title: str) -> Dict[str, Any]:
    """Sections 19.1-19.2: tracks and every robot's mode over time (finding, tracing, declared).

    Returns the first sim time of each mode reached by any robot, and where the centroid is
    relative to the source when the first robot declares it (m, upwind positive).
    """
    plt = _pyplot()
    robots = sorted(_tracers(signals))
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), gridspec_kw={'height_ratios': [2, 1]})
    _draw_tracks(axes[0], signals, robots, 40.0)
    _track_axes(axes[0], signals)
    numbers: Dict[str, Any] = {'first_time_s': {}}
    for robot in robots:
        status = signals['status'][robot]
        axes[1].plot(status['t'], status['mode'], drawstyle='steps-post', lw=0.9, label=robot)
        for mode in sorted(set(status['mode'].astype(int).tolist())):
            name = MODE_NAMES.get(mode, str(mode))
            first = float(status['t'][np.argmax(status['mode'] == mode)])
            numbers['first_time_s'][name] = min(first, numbers['first_time_s'].get(name, first))
    declared = numbers['first_time_s'].get(MODE_NAMES.get(MODE_SOURCE_DECLARED))
    if declared is not None:
        c = _centroid_xy(signals, robots)
        k = int(np.argmin(np.abs(c[:, 0] - declared)))
        numbers['declared_centroid_dx_m'] = float(c[k, 1] - signals['source'][0])
        numbers['declared_centroid_dy_m'] = float(c[k, 2] - signals['source'][1])
        axes[0].plot(c[k, 1], c[k, 2], 'r*', ms=12)
    modes = sorted({int(m) for r in robots for m in signals['status'][r]['mode']})
    axes[1].set_yticks(modes)
    axes[1].set_yticklabels([MODE_NAMES.get(m, str(m)) for m in modes])
    axes[1].set_xlabel('t [s]')
    axes[1].legend(loc='lower right', fontsize=7)
    axes[0].set_title(title, fontsize=9)
    _save(fig, path)
    return numbers


def fig_front_back(signals: Mapping[str, Any], path, robot: str) -> Dict[str, Any]:
    """Section 19.2: the front and back mean readings a robot uses, and its declaration.

    Returns the mean front and back readings over the last 20 s before the declaration (or
    the end) and the declaration time (s, nan if none).
    """
    plt = _pyplot()
    status = signals['status'][robot]
    t = status['t']
    declared = status['mode'] == MODE_SOURCE_DECLARED
    t_dec = float(t[np.argmax(declared)]) if declared.any() else math.nan
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(t, status['mean_front'], 'b-', lw=0.8, label='c_f (front mean)')
    ax.plot(t, status['mean_back'], 'r-', lw=0.8, label='c_b (back mean)')
    if not math.isnan(t_dec):
        ax.axvline(t_dec, color='k', lw=0.8, ls='--', label='declared')
    end = t_dec if not math.isnan(t_dec) else float(t[-1])
    last = (t >= end - 20.0) & (t <= end)
    numbers = {'robot': robot, 'declared_t_s': t_dec,
               'front_mean_last_20s': float(np.nanmean(status['mean_front'][last])),
               'back_mean_last_20s': float(np.nanmean(status['mean_back'][last]))}
    ax.set_xlabel('t [s]')
    ax.set_ylabel('odour (sensor units)')
    ax.set_title(f"{robot}: front and back means; last 20 s before the declaration c_f "
                 f"{numbers['front_mean_last_20s']:.3g}, c_b {numbers['back_mean_last_20s']:.3g}",
                 fontsize=9)
    ax.legend(loc='upper left', fontsize=7)
    _save(fig, path)
    return numbers


def fig_odour_grid(signals: Mapping[str, Any], path, layout: Sequence[Sequence[str]]
                   ) -> Dict[str, Any]:
    """Fig 18.11-like: each robot's raw odour along the run, panels placed as in the formation.

    ``layout``: rows of robot names (front row first, left to right; '' leaves a panel
    empty). Returns per robot the mean reading over the first and last thirds and the raw
    coefficient of variation.
    """
    plt = _pyplot()
    rows, cols = len(layout), max(len(r) for r in layout)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 2.4 * rows), squeeze=False)
    numbers: Dict[str, Any] = {}
    for i, row in enumerate(layout):
        for j in range(cols):
            ax = axes[i][j]
            robot = row[j] if j < len(row) else ''
            if not robot or robot not in signals['odour']:
                ax.axis('off')
                continue
            odour = signals['odour'][robot]
            t, value = odour['t'], odour['value']
            ax.plot(t, value, lw=0.4, color='k')
            third = (t[-1] - t[0]) / 3.0
            numbers[robot] = {'first_third_mean': float(np.mean(value[t <= t[0] + third])),
                              'last_third_mean': float(np.mean(value[t >= t[-1] - third])),
                              'raw_cv': float(np.std(value) / max(np.mean(value), 1e-12))}
            ax.set_title(f"{robot}: cv {numbers[robot]['raw_cv']:.2f}", fontsize=8)
    _save(fig, path)
    return numbers


def fig_wind_estimates(signals: Mapping[str, Any], path) -> Dict[str, Any]:
    """Fig 18.12-like: every robot's filtered wind direction (robot frame) against the truth.

    The truth is the world's flow at the robot turned into its frame by its true yaw.
    Returns per robot the mean and the sd of the filtered estimate's error (deg) while
    moving.
    """
    plt = _pyplot()
    robots = sorted(_tracers(signals))
    fig, axes = plt.subplots(len(robots), 1, figsize=(9, 1.7 * len(robots)), sharex=True,
                             squeeze=False)
    numbers: Dict[str, Any] = {}
    for ax, robot in zip(axes[:, 0], robots):
        status, flow, odom = (signals[k][robot] for k in ('status', 'flow', 'odom'))
        moving = status['mode'] != MODE_PARKED
        t = status['t'][moving]
        truth = wrap_angles(np.arctan2(-_at(flow, 'vy', t), -_at(flow, 'vx', t))
                            - np.interp(t, odom['t'], np.unwrap(odom['yaw'])))
        err = np.degrees(wrap_angles(status['wind_direction'][moving] - truth))
        ax.plot(t, np.degrees(status['wind_direction'][moving]), 'k-', lw=0.7)
        ax.plot(t, np.degrees(truth), 'b--', lw=0.6)
        ax.set_ylabel(f'{robot} [deg]', fontsize=8)
        numbers[robot] = {'error_mean_deg': float(np.nanmean(err)),
                          'error_sd_deg': float(np.nanstd(err))}
    axes[-1, 0].set_xlabel('t [s]')
    axes[0, 0].set_title('filtered wind-from direction, robot frame (dashed: true)',
                         fontsize=9)
    _save(fig, path)
    return numbers


def fig_tunnel3d(signals: Mapping[str, Any], path_tracks, path_odour, flyer: str,
                 window: int = 250) -> Dict[str, Any]:
    """Figs 20.2-20.3-like: top and side views, then top and bottom readings over time.

    Ground robots red, the flyer blue, outline every 40 s; the readings are raw with a
    ``window``-sample moving average. Returns the team numbers of the ground robots, the
    flyer's final and largest height (m) and the ratio of the mean bottom (ground) reading to
    the mean top (flyer) reading while moving.
    """
    plt = _pyplot()
    robots = sorted(_tracers(signals))
    ground = [r for r in robots if r != flyer]
    colours = {r: ('tab:blue' if r == flyer else 'tab:red') for r in robots}
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5))
    _draw_tracks(axes[0], signals, robots, 40.0, colours)
    _track_axes(axes[0], signals)
    ft = signals['odom'][flyer]
    axes[1].plot(ft['x'], ft['z'], color='tab:blue', lw=1.2)
    source = signals['source']
    axes[1].plot(source[0], source[2], 'ks', ms=6)
    axes[1].set_xlabel('x (upwind) [m]')
    axes[1].set_ylabel('z [m]')
    numbers = dict(_team_numbers(signals, ground))
    numbers['flyer_final_z_m'] = float(ft['z'][-1])
    numbers['flyer_max_z_m'] = float(np.max(ft['z']))
    axes[0].set_title(f"top view (ground red, flyer blue); epsilon {numbers['eps_m']:.3f} m",
                      fontsize=9)
    axes[1].set_title(f"side view of the flyer; final z {numbers['flyer_final_z_m']:.2f} m",
                      fontsize=9)
    _save(fig, path_tracks)
    kernel = np.ones(window) / window
    top = signals['odour'][flyer]
    t = top['t']
    bottom = np.mean([_at(signals['odour'][r], 'value', t) for r in ground], axis=0)
    moving = t >= _moving_from(signals, flyer)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, values, label in ((axes[0], top['value'], f'top ({flyer})'),
                              (axes[1], bottom, 'bottom (ground mean)')):
        ax.plot(t, values, color='0.6', lw=0.4, label='raw')
        if len(values) >= window:
            ax.plot(t[window - 1:], np.convolve(values, kernel, mode='valid'), 'k-', lw=1.2,
                    label=f'{window}-sample moving average')
        ax.set_title(label, fontsize=9)
        ax.set_xlabel('t [s]')
        ax.legend(loc='upper left', fontsize=7)
    axes[0].set_ylabel('odour (sensor units)')
    numbers['bottom_over_top'] = float(np.mean(bottom[moving]) /
                                       max(np.mean(top['value'][moving]), 1e-12))
    _save(fig, path_odour)
    return numbers
