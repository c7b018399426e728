"""Control laws of the graph-based formation plume tracer, as plain functions.

Every function here is one equation (or a small group) of thesis Part IV (chapters 17, 19, 20)
and its marine variant (chapter 24). They take numpy arrays and floats and return new values;
none of them holds state, reads a clock or touches ROS. Frames:

- robot frame: x forward, y left (REP-103);
- wind frame (uw-cw): uw points to where the wind comes FROM (upwind), cw 90 deg anticlockwise;
- ``theta`` is the upwind direction expressed in the frame the result is wanted in (the robot
  frame for Kheperas, the map frame for the marine leaders), so ``R(theta)`` maps wind-frame
  vectors into that frame.
"""

from __future__ import annotations

import math
from typing import Iterable, Optional, Tuple

import numpy as np
from plume_common.angles import wrap_angle

#: (17.9) maximum crosswind centring urge, dimensionless.
DEFAULT_CENTRING_MAX = 0.5


def rotation(theta: float, dims: int = 2) -> np.ndarray:
    """Return R(theta), the rotation by ``theta`` about the vertical axis.

    Parameters
    ----------
    theta : float
        Rotation angle in rad, counter-clockwise positive.
    dims : int
        2 for R(theta) of (17.6)-(17.9), 3 for R_z(theta) of (20.1)-(20.4).

    Returns
    -------
    numpy.ndarray
        ``(dims, dims)`` rotation matrix.
    """
    c, s = math.cos(theta), math.sin(theta)
    if dims == 2:
        return np.array([[c, -s], [s, c]])
    if dims == 3:
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    raise ValueError(f'dims must be 2 or 3, got {dims}')


def dynamic_bias(theta: float, bias_difference: np.ndarray, upwind_scale: float,
                 crosswind_scale: float, vertical_scale: float = 1.0,
                 rotation_matrix: Optional[np.ndarray] = None) -> np.ndarray:
    """Desired relative position beta_j of a neighbour, in the frame of ``theta``.

    Implements (17.6) ``beta_j = R(theta) diag(s_uw, s_cw) (p_j - p_i)`` in 2D and (20.4)
    ``beta_j = R_z(theta) diag(s_uw, s_cw, s_v) (p_j - p_i)`` in 3D.

    Parameters
    ----------
    theta : float
        Upwind direction in the output frame, rad.
    bias_difference : numpy.ndarray
        ``p_j - p_i``: the neighbour's formation bias minus the own bias, wind frame
        (uw, cw[, z]), m.
    upwind_scale, crosswind_scale, vertical_scale : float
        s_uw, s_cw, s_v, dimensionless.
    rotation_matrix : numpy.ndarray, optional
        ``rotation(theta, dims)`` when the caller has it already (one per control cycle for
        all neighbours); built here otherwise.

    Returns
    -------
    numpy.ndarray
        beta_j, m, in the frame of ``theta`` (2 or 3 components like ``bias_difference``).
    """
    diff = np.asarray(bias_difference, dtype=float)
    dims = diff.shape[0]
    scales = [upwind_scale, crosswind_scale, vertical_scale][:dims]
    if rotation_matrix is None:
        rotation_matrix = rotation(theta, dims)
    # (17.6) / (20.4) rotated, scaled bias
    return rotation_matrix @ (np.asarray(scales) * diff)


def laplacian_feedback(relative_positions: Iterable[np.ndarray],
                       biases: Iterable[np.ndarray], dims: int = 2) -> np.ndarray:
    """Formation-control urge u_f of one node.

    (17.5) ``u_f = -sum_j L_ij (x_j - beta_j)``. With the Laplacian (17.4) (``L_ii = deg``,
    ``L_ij = -1`` for neighbours) and the node's own relative position and bias both zero,
    this is ``sum_{j in N(i)} (x_j - beta_j)``; (20.3) is the same sum with a z component and
    (24.6) the same with ``x_j`` the absolute-position difference.

    Parameters
    ----------
    relative_positions : iterable of numpy.ndarray
        Measured position of each active neighbour relative to the node, m.
    biases : iterable of numpy.ndarray
        Desired relative position beta_j of the same neighbours, same frame, m.
    dims : int
        Dimension of the result when there is no neighbour (2 or 3).

    Returns
    -------
    numpy.ndarray
        u_f in m (dimensionless urge per metre of formation error); zeros if no neighbour.
    """
    total = None
    for x_j, beta_j in zip(relative_positions, biases):
        term = np.asarray(x_j, dtype=float) - np.asarray(beta_j, dtype=float)
        total = term if total is None else total + term
    if total is None:
        return np.zeros(dims)
    return total


def upwind_urge(theta: float, dims: int = 2, current_speed: float = 0.0,
                flow_weight: float = 1.0,
                rotation_matrix: Optional[np.ndarray] = None) -> np.ndarray:
    """Upwind (rheotaxis) urge u_w.

    (17.8) ``u_w = R(theta) [1, 0]``; (20.1) with a null z component; (24.9)
    ``u_w = R(theta) [1 + |w| / k_w, 0]`` when a current speed is known.

    Parameters
    ----------
    theta : float
        Upwind direction in the output frame, rad.
    dims : int
        2 or 3.
    current_speed : float
        |w|, flow speed added to the urge (24.9), m/s; 0 for (17.8).
    flow_weight : float
        k_w, the weight of this behaviour in (24.11); divides |w| in (24.9).
    rotation_matrix : numpy.ndarray, optional
        ``rotation(theta, dims)`` when the caller has it already; built here otherwise.

    Returns
    -------
    numpy.ndarray
        u_w, dimensionless.
    """
    base = np.zeros(dims)
    base[0] = 1.0 + (current_speed / flow_weight if current_speed else 0.0)  # (24.9)
    if rotation_matrix is None:
        rotation_matrix = rotation(theta, dims)
    return rotation_matrix @ base  # (17.8) / (20.1)


def centring_error(mean_left: float, mean_right: float, centring_gain: float,
                   centring_max: float = DEFAULT_CENTRING_MAX) -> float:
    """Logistic crosswind centring response, dimensionless.

    ``-u_c^max + 2 u_c^max / (1 + exp(-(c_l - c_r) / k_l))`` of (17.9), also the windless
    centring error delta_c of (19.4).

    Parameters
    ----------
    mean_left, mean_right : float
        c_l and c_r, mean max-filtered odour left and right of the centre (sensor units).
    centring_gain : float
        k_l, sensor units (same order as the sensor's dynamic range).
    centring_max : float
        u_c^max (0.5 in the thesis).

    Returns
    -------
    float
        Value in (-u_c^max, u_c^max): positive moves towards the left (+cw) side.
    """
    if centring_gain <= 0.0:
        raise ValueError(f'centring_gain (k_l) must be > 0, got {centring_gain}')
    exponent = -(mean_left - mean_right) / centring_gain
    exponent = min(max(exponent, -700.0), 700.0)  # keep exp() finite
    # (17.9) / (19.4) logistic centring
    return -centring_max + 2.0 * centring_max / (1.0 + math.exp(exponent))


def centring_urge(theta: float, mean_left: float, mean_right: float, centring_gain: float,
                  centring_max: float = DEFAULT_CENTRING_MAX, dims: int = 2,
                  rotation_matrix: Optional[np.ndarray] = None) -> np.ndarray:
    """Plume-centring urge u_c = R(theta) [0, logistic(c_l - c_r)] of (17.9), (20.2), (24.10).

    Parameters
    ----------
    theta : float
        Upwind direction in the output frame, rad.
    mean_left, mean_right : float
        c_l, c_r (sensor units).
    centring_gain : float
        k_l (sensor units).
    centring_max : float
        u_c^max.
    dims : int
        2 or 3 (null z component, (20.2)).
    rotation_matrix : numpy.ndarray, optional
        ``rotation(theta, dims)`` when the caller has it already; built here otherwise.

    Returns
    -------
    numpy.ndarray
        u_c, dimensionless.
    """
    base = np.zeros(dims)
    base[1] = centring_error(mean_left, mean_right, centring_gain, centring_max)
    if rotation_matrix is None:
        rotation_matrix = rotation(theta, dims)
    return rotation_matrix @ base  # (17.9)


def aggregate(upwind: np.ndarray, centring: np.ndarray, formation: np.ndarray,
              upwind_weight: float = 1.0, centring_weight: float = 1.0,
              formation_weight: float = 1.0) -> np.ndarray:
    """Weighted behaviour sum (17.10) / (24.11): ``u = k_w u_w + k_c u_c + k_f u_f``.

    Parameters
    ----------
    upwind, centring, formation : numpy.ndarray
        u_w, u_c, u_f (same dimension).
    upwind_weight, centring_weight, formation_weight : float
        k_w, k_c, k_f.

    Returns
    -------
    numpy.ndarray
        u.
    """
    # (17.10) behaviour aggregation
    return (upwind_weight * np.asarray(upwind, dtype=float)
            + centring_weight * np.asarray(centring, dtype=float)
            + formation_weight * np.asarray(formation, dtype=float))


def unicycle_command(u: np.ndarray, linear_gain: float, angular_gain: float,
                     max_linear: float, max_angular: float) -> Tuple[float, float]:
    """Saturated (v, omega) from the urge u in the robot frame, (17.12)-(17.13).

    Parameters
    ----------
    u : numpy.ndarray
        Aggregated urge in the robot frame (u_x, u_y, ...).
    linear_gain : float
        k_v, m/s per unit urge (folds in the thesis' low-level speed translation).
    angular_gain : float
        k_omega, rad/s per unit urge.
    max_linear : float
        v_max, m/s.
    max_angular : float
        omega_max, rad/s.

    Returns
    -------
    tuple of float
        (v in m/s, 0 <= v <= v_max; omega in rad/s, |omega| <= omega_max).
    """
    v = min(max(linear_gain * float(u[0]), 0.0), max_linear)  # (17.12)
    omega = min(max(angular_gain * float(u[1]), -max_angular), max_angular)  # (17.13)
    return v, omega


def speed_heading_command(u: np.ndarray, speed_gain: float,
                          max_speed: float) -> Tuple[float, float]:
    """Speed and heading reference from the urge u in the map frame, (24.12)-(24.13).

    Parameters
    ----------
    u : numpy.ndarray
        Aggregated urge in the map frame.
    speed_gain : float
        m/s per unit urge (1 reproduces (24.12) literally).
    max_speed : float
        v_max, m/s.

    Returns
    -------
    tuple of float
        (speed in m/s within [0, v_max], heading in rad in (-pi, pi]).
    """
    speed = min(max(speed_gain * float(np.hypot(u[0], u[1])), 0.0), max_speed)  # (24.12)
    heading = wrap_angle(math.atan2(float(u[1]), float(u[0])))  # (24.13)
    return speed, heading


def proportional_crosswind_scale(mean_left: float, mean_centre: float, mean_right: float,
                                 crosswind_gain: float) -> float:
    """Proportional crosswind scale (17.7): ``s_cw = k_cw (c_l + c_r) / (1 + c_c)``.

    Parameters
    ----------
    mean_left, mean_centre, mean_right : float
        c_l, c_c, c_r (sensor units).
    crosswind_gain : float
        k_cw (dimensionless).

    Returns
    -------
    float
        s_cw before bounds, dimensionless.
    """
    return crosswind_gain * (mean_left + mean_right) / (1.0 + mean_centre)  # (17.7)


def integral_crosswind_scale(scale: float, mean_left: float, mean_centre: float,
                             mean_right: float, crosswind_gain: float, dt: float,
                             lower: float, upper: float) -> float:
    """One step of the integral crosswind scaling law (17.14) / (20.5) / (24.8), bounded.

    ``ds_cw/dt = k_cw ((c_l + c_r) - c_c)``, integrated with forward Euler over ``dt``.

    Parameters
    ----------
    scale : float
        Current s_cw.
    mean_left, mean_centre, mean_right : float
        c_l, c_c, c_r (sensor units).
    crosswind_gain : float
        k_cw in 1/(sensor unit * s). Deviation: the thesis gives the law in continuous time
        and its k_cw values per control cycle; we integrate over the elapsed time so the
        result does not depend on the control rate (k_cw[per s] = k_cw[per cycle] / period).
    dt : float
        Elapsed time, s.
    lower, upper : float
        Bounds of s_cw (minimum safe distance, arena / (24.16)).

    Returns
    -------
    float
        New s_cw within [lower, upper].
    """
    rate = crosswind_gain * ((mean_left + mean_right) - mean_centre)  # (17.14)
    return min(max(scale + rate * dt, lower), upper)


def integral_vertical_scale(scale: float, mean_top: float, mean_bottom: float,
                            vertical_gain: float, dt: float, lower: float,
                            upper: float) -> float:
    """One step of the vertical scaling law (20.6): ``ds_v/dt = k_v (0.66 c_t - c_b)``, bounded.

    Parameters
    ----------
    scale : float
        Current s_v.
    mean_top, mean_bottom : float
        c_t, c_b: mean max-filtered odour of the top (flying) and bottom (ground) robots.
    vertical_gain : float
        k_v of (20.6), 1/(sensor unit * s).
    dt : float
        Elapsed time, s.
    lower, upper : float
        Bounds of s_v (vertical limits of the flying robot).

    Returns
    -------
    float
        New s_v within [lower, upper].
    """
    rate = vertical_gain * (0.66 * mean_top - mean_bottom)  # (20.6)
    return min(max(scale + rate * dt, lower), upper)


def vertical_centring_urge(mean_upper: float, mean_lower: float, centring_gain: float,
                           centring_max: float = DEFAULT_CENTRING_MAX,
                           vertical_centring_gain: float = 1.0) -> np.ndarray:
    """Vertical plume-centring urge u_v = [0, 0, u_z] (beyond the thesis; 20.2 names the need).

    The analogue of (17.9) on the vertical axis: where (17.9) moves the formation crosswind
    by the logistic of (c_l - c_r) / k_l, this moves it up or down by the same logistic of
    (c_t - c_b) / k_l, times k_z and kept within u_c^max like (17.9)::

        u_z = clip(k_z (-u_c^max + 2 u_c^max / (1 + exp(-(c_t - c_b) / k_l))), -u_c^max, u_c^max)

    c_t and c_b are the means of the robots above and below the formation's vertical centre
    (the pair of (20.6)'s c_t and c_b, but about the centre so that a formation of flyers
    only is balanced). The urge is in every frame of R_z(theta) (20.1)-(20.4) the same, as
    R_z leaves the vertical axis alone. Only flying robots can follow it (ground robots have
    no vertical velocity), so it moves a formation whose robots all fly towards the plume's
    height; with ground robots it is opposed by their formation urge (20.3).

    Parameters
    ----------
    mean_upper, mean_lower : float
        c_t, c_b: mean max-filtered odour above / below the formation's vertical centre.
    centring_gain : float
        k_l of (17.9), sensor units (normalises the difference).
    centring_max : float
        u_c^max of (17.9): the bound of |u_z|.
    vertical_centring_gain : float
        k_z, dimensionless (0: no urge; 1: exactly (17.9) on the vertical axis).

    Returns
    -------
    numpy.ndarray
        (0, 0, u_z), dimensionless; positive moves up.
    """
    if vertical_centring_gain <= 0.0:
        return np.zeros(3)
    # (17.9) logistic of (c_t - c_b) instead of (c_l - c_r)
    logistic = centring_error(mean_upper, mean_lower, centring_gain, centring_max)
    u_z = min(max(vertical_centring_gain * logistic, -centring_max), centring_max)
    return np.array([0.0, 0.0, u_z])


def finding_scales(wind_speed: float) -> Tuple[float, float]:
    """Plume-finding scale factors (19.2)-(19.3) from the measured wind speed.

    Parameters
    ----------
    wind_speed : float
        v_w, magnitude of the measured wind velocity, m/s.

    Returns
    -------
    tuple of float
        (s_uw, s_cw), the upwind and crosswind spacing of the diagonal formation for unit
        biases (m per unit bias).
    """
    v = max(float(wind_speed), 0.0)
    if v <= 0.3:
        upwind_scale = -9.6 * math.exp(-8.8 * v) - 2.6 * v + 4.4  # (19.2), v_w <= 0.3
    else:
        upwind_scale = 2.8 * math.exp(-1.3 * v) - 0.07 * v + 1.1  # (19.2), v_w > 0.3
    crosswind_scale = 8.3 * math.exp(-11.1 * v) - 0.007 * v + 0.15  # (19.3)
    return upwind_scale, crosswind_scale


def marine_scale_bound(follower_depth: float, base_distance: float) -> float:
    """Upper bound of s_cw for the marine triangle (24.16): ``2 sqrt(1 - (D/d)^2)``.

    Parameters
    ----------
    follower_depth : float
        D, follower depth, m.
    base_distance : float
        d, base inter-vehicle distance, m.

    Returns
    -------
    float
        The strict upper bound of s_cw (dimensionless).
    """
    if base_distance <= 0.0 or follower_depth >= base_distance:
        raise ValueError('marine scale bound needs 0 <= follower_depth < base_distance, '
                         f'got D={follower_depth}, d={base_distance}')
    return 2.0 * math.sqrt(1.0 - (follower_depth / base_distance) ** 2)  # (24.16)


def freshness(salinity: float, salinity_bound: float) -> float:
    """Freshness (24.1): ``c_i = S_max - S_i``, in ppt.

    Parameters
    ----------
    salinity : float
        S_i, measured salinity, ppt.
    salinity_bound : float
        S_max, salinity upper bound of the environment, ppt (50 by default in the thesis).

    Returns
    -------
    float
        Concentration-like value (ppt), larger in fresher water.
    """
    return salinity_bound - salinity  # (24.1)


def range_bearing_to_position(range_m: float, bearing: float,
                              elevation: float = 0.0, dims: int = 2) -> np.ndarray:
    """Convert a range, bearing (and elevation) to a Cartesian position in the robot frame.

    Parameters
    ----------
    range_m : float
        Range, m.
    bearing : float
        Azimuth, rad, counter-clockwise from the robot's x axis.
    elevation : float
        Elevation above the robot's x-y plane, rad (20.x).
    dims : int
        2 or 3.

    Returns
    -------
    numpy.ndarray
        (x, y[, z]) in m.
    """
    horizontal = range_m * math.cos(elevation)
    point = [horizontal * math.cos(bearing), horizontal * math.sin(bearing)]
    if dims == 3:
        point.append(range_m * math.sin(elevation))
    return np.array(point)
