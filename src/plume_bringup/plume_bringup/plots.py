"""Thesis-style plots of one recorded mission (used by ``plume-analyze``)."""

from __future__ import annotations

import pathlib
from typing import Dict, List

import numpy as np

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
