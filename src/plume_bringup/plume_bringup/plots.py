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
