"""Full-3D centring with several flyers (beyond the thesis): vertical urge and classes."""

import math

import numpy as np
import pytest

from formation_control.config import load_formation
from formation_control.core import NeighbourMeasurement, Share, TracerCore, TracerParams
from formation_control.core import behaviours as bh


def test_vertical_urge_points_to_the_stronger_layer():
    up = bh.vertical_centring_urge(900.0, 100.0, 1000.0, 0.5, 1.0)
    down = bh.vertical_centring_urge(100.0, 900.0, 1000.0, 0.5, 1.0)
    assert up[0] == up[1] == 0.0
    assert up[2] > 0.0 > down[2]
    assert up[2] == pytest.approx(-down[2])
    # k_z = 1 is (17.9)'s logistic on the vertical axis
    assert up[2] == pytest.approx(bh.centring_error(900.0, 100.0, 1000.0, 0.5))
    assert bh.vertical_centring_urge(300.0, 300.0, 1000.0, 0.5, 1.0)[2] == 0.0


def test_vertical_urge_is_bounded_by_the_centring_maximum():
    for gain in (1.0, 3.0, 50.0):
        u = bh.vertical_centring_urge(1e6, 0.0, 1000.0, 0.5, gain)[2]
        assert 0.0 < u <= 0.5
        assert bh.vertical_centring_urge(0.0, 1e6, 1000.0, 0.5, gain)[2] >= -0.5
    assert bh.vertical_centring_urge(1e6, 0.0, 1000.0, 0.5, 50.0)[2] == pytest.approx(0.5)
    # near balance it is k_z times the (17.9) slope: k_z u_max / 2 (c_t - c_b) / k_l
    assert bh.vertical_centring_urge(10.0, 0.0, 1000.0, 0.5, 2.0)[2] == pytest.approx(
        2.0 * 0.5 / 2.0 * 10.0 / 1000.0, rel=1e-3)


def test_vertical_urge_is_zero_when_off():
    assert np.array_equal(bh.vertical_centring_urge(900.0, 0.0, 1000.0, 0.5, 0.0), np.zeros(3))
    assert TracerParams().vertical_centring_gain == 0.0
    with pytest.raises(ValueError, match='vertical_centring_gain'):
        TracerParams(vertical_centring_gain=-1.0).validate()


def test_full_3d_classes_of_the_square_and_the_single_flyer():
    square = load_formation('square5_flyers')
    full = square.full_3d_classes()
    assert full['left'] == ['f1', 'f4'] and full['right'] == ['f2', 'f5']
    assert full['centre'] == ['f3']
    assert full['upper'] == ['f1', 'f2'] and full['lower'] == ['f4', 'f5']
    # the thesis's classes are unchanged: left / right from the bottom layer only
    thesis = load_formation('line3_flyer').classes()
    assert thesis['left'] == ['k1'] and thesis['right'] == ['k3'] and thesis['centre'] == ['k2']
    flyer = load_formation('line3_flyer').full_3d_classes()
    assert flyer['centre'] == ['k2', 'f1'] and flyer['upper'] == ['f1']
    assert flyer['lower'] == ['k1', 'k2', 'k3']
    two_d = load_formation('line3').full_3d_classes()
    assert two_d['upper'] == [] and two_d['lower'] == []


def _square_core(gain, top, bottom, readings=None):
    """f3 (the centre flyer) after two cycles with the given layer readings."""
    params = TracerParams(vertical_centring_gain=gain, centring_gain=1000.0,
                          park_until_odour=False, range_period=0.1, share_expiry=0.5,
                          vertical_gain=0.0, vertical_scale_initial=0.3,
                          vertical_scale_min=0.3, vertical_scale_max=0.3,
                          vertical_speed_gain=0.1, max_vertical_speed=0.1,
                          altitude_min=0.0, altitude_max=2.0)
    core = TracerCore(params, 'f3', load_formation('square5_flyers'))
    readings = readings or {'f1': top, 'f2': top, 'f4': bottom, 'f5': bottom}
    # neighbours exactly where the formation wants them (u_f = 0): biases x s_v / s_cw
    where = {'f1': (0.5, 0.15), 'f2': (-0.5, 0.15), 'f4': (0.5, -0.15), 'f5': (-0.5, -0.15)}
    core.add_pose(altitude=1.0)
    out = None
    for t in (0.0, 0.1):
        core.add_wind(0.0, 1.0, t)
        core.add_odour(200.0, t)
        for rid, value in readings.items():
            core.add_share(Share(robot_id=rid, max_filtered_odour=value), t)
            y, z = where[rid]
            core.add_range(NeighbourMeasurement(rid, math.hypot(y, z), math.atan2(y, 0.0),
                                                math.atan2(z, abs(y)), t))
        out = core.step(t)
    return core, out


def test_tracer_climbs_towards_the_stronger_upper_layer():
    core, out = _square_core(1.0, top=800.0, bottom=100.0)
    expected = bh.centring_error(800.0, 100.0, 1000.0, 0.5)
    assert core.vertical_urge == pytest.approx(expected)
    assert out.vertical_velocity == pytest.approx(0.1 * expected, abs=2e-3)
    core, out = _square_core(1.0, top=100.0, bottom=800.0)
    assert core.vertical_urge < 0.0 and out.vertical_velocity < 0.0


def test_tracer_without_the_option_has_no_vertical_urge():
    core, out = _square_core(0.0, top=800.0, bottom=100.0)
    assert core.vertical_urge == 0.0
    assert out.vertical_velocity == pytest.approx(0.0, abs=2e-3)


def test_crosswind_centring_uses_the_flyers_of_every_layer():
    # only the top-left flyer is in the plume (it does not reach the bottom layer)
    plume_up_left = {'f1': 800.0, 'f2': 0.0, 'f4': 0.0, 'f5': 0.0}
    core, out = _square_core(1.0, 0.0, 0.0, plume_up_left)
    assert out.status.mean_left == pytest.approx(400.0)       # mean(f1, f4), every layer
    assert out.status.mean_right == pytest.approx(0.0)
    # (17.9): turn left, towards f1 (k_omega = 0.5; u_f is null)
    assert out.angular_velocity == pytest.approx(
        0.5 * bh.centring_error(400.0, 0.0, 1000.0, 0.5), abs=2e-3)
    assert out.angular_velocity > 0.04
    # off (the thesis): left / right are the bottom layer only, which reads nothing
    core, out = _square_core(0.0, 0.0, 0.0, plume_up_left)
    assert out.status.mean_left == 0.0 and out.status.mean_right == 0.0
    assert out.angular_velocity == pytest.approx(0.0, abs=1e-3)


def test_crosswind_scale_uses_the_centre_flyer_as_c_c():
    # (20.5) over every layer: ds_cw/dt = k_cw ((c_l + c_r) - c_c), c_c the centre flyer f3
    readings = {'f1': 800.0, 'f4': 800.0, 'f2': 800.0, 'f5': 800.0}
    core, _ = _square_core(1.0, 0.0, 0.0, readings)
    k_cw = TracerParams().crosswind_gain
    assert core.crosswind_scale == pytest.approx(1.0 + k_cw * (1600.0 - 200.0) * 0.1)
    # off: the thesis's classes find no centre robot on the bottom layer: s_cw is held
    core, _ = _square_core(0.0, 0.0, 0.0, readings)
    assert core.crosswind_scale == 1.0


def test_all_flyer_formation_re_forms_over_every_layer():
    """Losing a bottom flyer of the square: the biases stay centred over all five flyers."""
    square = load_formation('square5_flyers')
    lowest_only = square.without(['f4'])
    every_layer = square.without(['f4'], all_layers=True)
    assert every_layer.crosswind_bias == tuple(c for r, c in zip(square.robot_ids,
                                                                 square.crosswind_bias)
                                               if r != 'f4')
    classes = every_layer.full_3d_classes()
    assert classes['left'] and classes['right'] and classes['centre'], classes
    # re-centred on the one flyer left in the lowest layer, the square would lose a side
    assert lowest_only.crosswind_bias != every_layer.crosswind_bias
