"""Vertical structure of the Part V freshwater plume (25.1, Fig 25.1) as a 0.5 m AUV sees it."""

import numpy as np
import pytest

from plume_sim.core.freshwater import AnalyticFreshwaterPlume, JET_SPREAD, make_salinity_field
from plume_sim.core.flow import UniformFlow

SOURCE = (100.0, 20.0, 0.0)


def _plume(**kwargs):
    return AnalyticFreshwaterPlume(SOURCE, (-1.0, 0.0, 0.0), 0.05, np.random.default_rng(0),
                                   intermittency_std=0.0, meander_std=0.0, **kwargs)


def _deepest(plume):
    """Return (depth m, downstream distance m) of the deepest point of the 34.98 ppt contour."""
    depths = np.arange(0.0, 4.0, 0.02)
    best = (0.0, 0.0)
    for x in np.arange(25.0, 100.0, 0.5):
        s = plume.salinity(np.column_stack([np.full_like(depths, x),
                                            np.full_like(depths, 20.0), -depths]))
        if np.any(s <= 34.98):
            best = max(best, (float(depths[s <= 34.98].max()), 100.0 - x))
    return best


def _ratio(plume, xi):
    """Freshness at 0.5 m depth over freshness at the surface, on the centre line."""
    top, below = plume.fraction(np.array([[100.0 - xi, 20.0, 0.0], [100.0 - xi, 20.0, -0.5]]))
    return below / top


@pytest.mark.parametrize('jet_spread', [JET_SPREAD, 0.0])
def test_contour_is_two_metres_deep_with_either_depth_law(jet_spread):
    """Both laws are shaped to Fig 25.1: the 34.98 ppt contour reaches ~2 m below the surface."""
    depth, _ = _deepest(_plume(jet_spread=jet_spread))
    assert depth == pytest.approx(2.0, abs=0.15)


def test_jet_law_deepens_the_plume_near_the_hose():
    """The jet spreads the fresh water down near the hose, where the linear law kept it thin.

    Under the former linear law a 0.5 m-deep AUV 5 m from the hose read 2 % of the surface
    freshness and 24 % at 10 m; under the jet law 46 % and 72 %.
    """
    jet, linear = _plume(), _plume(jet_spread=0.0)
    assert _ratio(linear, 5.0) < 0.05
    assert _ratio(linear, 10.0) < 0.3
    assert _ratio(jet, 5.0) > 0.4
    assert _ratio(jet, 10.0) > 0.65
    # the deepest point of the contour moves from 2L/3 = 50 m towards the hose
    assert _deepest(linear)[1] == pytest.approx(50.0, abs=3.0)
    assert _deepest(jet)[1] < 35.0


def test_depth_spread_starts_at_the_outlet_and_saturates():
    """sigma_z: 0.05 m at the hose, initial slope jet_spread, increasing, bounded."""
    plume = _plume()
    xi = np.linspace(0.0, 75.0, 301)
    sigma = plume.depth_spread(xi)
    assert sigma[0] == pytest.approx(0.05)
    assert (sigma[1] - sigma[0]) / (xi[1] - xi[0]) == pytest.approx(JET_SPREAD, rel=0.02)
    assert np.all(np.diff(sigma) > 0)
    assert sigma[-1] < 0.05 + plume.depth_saturation
    assert plume.depth_spread(np.array([-5.0]))[0] == pytest.approx(0.05)   # upstream


def test_length_and_width_unchanged_by_the_depth_law():
    """The surface contour stays ~75 m long and ~25 m wide (Fig 25.1)."""
    plume = _plume()
    xs = np.arange(0.0, 108.0, 0.25)
    surface = plume.salinity(np.column_stack([xs, np.full_like(xs, 20.0), np.zeros_like(xs)]))
    inside = xs[surface <= 34.98]
    assert np.ptp(inside) == pytest.approx(75.0, abs=2.0)
    ys = np.arange(0.0, 40.0, 0.1)
    widths = []
    for x in np.arange(30.0, 100.0, 1.0):
        s = plume.salinity(np.column_stack([np.full_like(ys, x), ys, np.zeros_like(ys)]))
        widths.append(np.ptp(ys[s <= 34.98]) if np.any(s <= 34.98) else 0.0)
    assert max(widths) == pytest.approx(25.0, abs=1.5)


def test_freshness_is_of_the_order_of_the_sensor_noise():
    """25.1: the plume-to-sea salinity differences are of the order of the 0.1 ppt noise."""
    plume = _plume()
    xi = np.array([5.0, 10.0, 30.0, 50.0])
    fresh = 35.0 * plume.fraction(np.column_stack([100.0 - xi, np.full(4, 20.0), np.zeros(4)]))
    assert np.all(fresh > 0.05) and np.all(fresh < 1.0)
    assert 35.0 * plume.fraction(np.array([[99.99, 20.0, 0.0]]))[0] == pytest.approx(1.05, 0.01)


def test_jet_spread_is_configurable_and_checked():
    """``salinity.jet_spread`` reaches the model through the scenario config; bad values fail."""
    flow = UniformFlow((-0.05, 0.0, 0.0))
    field = make_salinity_field({'model': 'analytic', 'jet_spread': 0.0}, SOURCE, flow,
                                np.random.default_rng(1))
    assert field.jet_spread == 0.0
    with pytest.raises(ValueError, match='jet_spread'):
        _plume(jet_spread=-0.1)
    with pytest.raises(ValueError, match='jet_spread'):
        make_salinity_field({'model': 'analytic', 'jet_spread': 'wide'}, SOURCE, flow,
                            np.random.default_rng(1))
