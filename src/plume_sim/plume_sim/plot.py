"""Plot a scenario's plume: a filament snapshot and the time-averaged concentration (top view).

``python -m plume_sim.plot wind_tunnel --seconds 40 --out results/plots/plume_wind_tunnel.png``

For marine scenarios the surface and 0.5 m-depth salinity are drawn instead. This is a
documentation aid (what the robots sense), not a test.
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from plume_sim.core.world import World


def plume_figure(scenario: str, seconds: float, seed: int, height: float,
                 resolution: float):
    """Run ``scenario`` headless for ``seconds`` and return a matplotlib figure."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    world = World.from_config({'scenario': scenario}, [], seed=seed)
    lo, hi = world.arena
    xs = np.arange(lo[0], hi[0] + 1e-9, resolution)
    ys = np.arange(lo[1], hi[1] + 1e-9, resolution)
    gx, gy = np.meshgrid(xs, ys)
    marine = world.plume is None and world.salinity_field is not None
    if marine:
        fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        for _ in range(int(seconds / world.dt)):
            world.step()
        for ax, depth in zip(axes, (0.0, 0.5)):
            pts = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, -depth)])
            sal = world.salinity(pts).reshape(gx.shape)
            im = ax.pcolormesh(xs, ys, sal, shading='auto', cmap='viridis_r',
                               vmin=min(34.0, float(sal.min())), vmax=35.0)
            ax.contour(xs, ys, sal, levels=[34.98], colors='w', linewidths=0.8)
            ax.set_title(f'{scenario}: salinity at {depth:.1f} m depth, t = {world.t:.0f} s '
                         '(white: 34.98 ppt)')
            ax.set_ylabel('y (m)')
            ax.set_aspect('equal')
            fig.colorbar(im, ax=ax, label='ppt')
        axes[-1].set_xlabel('x (m)')
        fig.tight_layout()
        return fig
    pts = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, height)])
    total = np.zeros(gx.size)
    samples = 0
    warmup = (hi[0] - lo[0]) / max(float(np.linalg.norm(world.mean_flow[:2])), 0.1)
    steps = int((warmup + seconds) / world.dt)
    every = max(1, int(round(0.25 / world.dt)))
    for k in range(steps):
        world.step()
        if world.t >= warmup and k % every == 0:
            total += world.concentration(pts)
            samples += 1
    mean = (total / max(samples, 1)).reshape(gx.shape)
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    pos, width = world.filaments()
    dots = axes[0].scatter(pos[:, 0], pos[:, 1], s=2 + 200 * width ** 2, c=pos[:, 2],
                           cmap='plasma', alpha=0.6)
    fig.colorbar(dots, ax=axes[0], label='z (m)')
    axes[0].set_title(f'{scenario}: {len(width)} filaments at t = {world.t:.0f} s '
                      f'(colour: height)')
    im = axes[1].pcolormesh(xs, ys, mean, shading='auto', cmap='magma')
    axes[1].set_title(f'mean concentration at z = {height:.2f} m over {seconds:.0f} s')
    fig.colorbar(im, ax=axes[1], label='world units')
    for ax in axes:
        ax.plot(*world.source_position[:2], 'c*', ms=12)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect('equal')
        ax.set_ylabel('y (m)')
    axes[-1].set_xlabel('x (m) — wind blows towards -x')
    fig.tight_layout()
    return fig


def main(argv=None) -> None:
    """Write the plume figure of a scenario to a PNG file."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('scenario', nargs='?', default='wind_tunnel')
    parser.add_argument('--seconds', type=float, default=30.0, help='averaging time (s)')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--height', type=float, default=0.05, help='sampling height (m)')
    parser.add_argument('--resolution', type=float, default=0.05, help='grid step (m)')
    parser.add_argument('--out', default=None, help='PNG path (default results/plots/...)')
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out or f'results/plots/plume_{pathlib.Path(args.scenario).stem}.png')
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = plume_figure(args.scenario, args.seconds, args.seed, args.height, args.resolution)
    fig.savefig(out, dpi=110)
    print(f'wrote {out}')


if __name__ == '__main__':
    main()
