"""Vehicle models: Khepera differential drive, flying proxy, MEDUSA 3-DOF dynamics, unicycle.

Every vehicle keeps a pose ``(x, y, z, yaw)`` in the map frame (m, rad), takes its command
through ``command_twist`` or ``command_reference`` and is advanced by ``step(t, dt, flow)``,
where ``flow(points, t)`` is the wind/current field (used by marine vehicles for drift).
Each vehicle class declares its capabilities as class attributes (:class:`Vehicle`:
``accepts_twist``, ``accepts_reference``, ``has_wheel_encoders``, ``has_navigation``,
``has_modem``); the world, the world node and the headless runner read them instead of lists
of platform names.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Tuple

import numpy as np
from plume_common.angles import wrap_angle

FlowFunction = Callable[[np.ndarray, float], np.ndarray]


class Vehicle:
    """Common state of every vehicle: name, platform, pose, velocity, body size.

    Parameters
    ----------
    name : str
        vehicle id (e.g. ``k1``).
    platform : str
        platform name.
    pose : sequence of 4 float
        initial (x, y, z, yaw) in m, m, m, rad.
    radius : float
        m, body radius (IR occlusion).
    height : float
        m, body height (IR occlusion).

    Attributes
    ----------
    accepts_twist, accepts_reference : bool
        class capabilities: takes ``command_twist`` (``cmd_vel``) / ``command_reference``
        (``reference``).
    has_wheel_encoders : bool
        the world reports its wheel increments (``wheel_encoders``).
    has_navigation : bool
        it has a navigation solution (``navigation/odom``: GPS/compass or AUV navigation; the
        flyer's traversing-system position).
    has_modem : bool
        it carries an acoustic modem by default (``World.add_vehicle``).
    """

    accepts_twist = False
    accepts_reference = False
    has_wheel_encoders = False
    has_navigation = False
    has_modem = False

    def __init__(self, name: str, platform: str, pose: Sequence[float], radius: float,
                 height: float) -> None:
        pose = np.asarray(pose, dtype=float).reshape(-1)
        if pose.shape != (4,) or not np.all(np.isfinite(pose)):
            raise ValueError(f'vehicle {name}: pose must be 4 finite numbers (x, y, z, yaw), '
                             f'got {pose!r}')
        self.name = name
        self.platform = platform
        self.x, self.y, self.z = float(pose[0]), float(pose[1]), float(pose[2])
        self.yaw = wrap_angle(float(pose[3]))
        self.radius = float(radius)
        self.height = float(height)
        # world-frame velocity (vx, vy, vz) m/s and yaw rate rad/s over the last step
        self._velocity = np.zeros(4)

    def pose(self) -> np.ndarray:
        """Return ``[x, y, z, yaw]`` (m, m, m, rad)."""
        return np.array([self.x, self.y, self.z, self.yaw])

    def velocity(self) -> np.ndarray:
        """Return ``[vx, vy, vz, yaw_rate]`` in the map frame (m/s, rad/s)."""
        return self._velocity.copy()

    def body_velocity(self) -> np.ndarray:
        """Return ``[u, v, w, r]``: surge, sway, heave (m/s, body frame) and yaw rate (rad/s)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        vx, vy, vz, r = self._velocity
        return np.array([c * vx + s * vy, -s * vx + c * vy, vz, r])

    def command_twist(self, v: float, omega: float, vz: float = 0.0) -> None:
        """Set a body twist command (m/s, rad/s, m/s)."""
        raise ValueError(f'{self.platform} {self.name} does not take twist commands')

    def command_reference(self, speed: float, heading: float, depth: float = 0.0) -> None:
        """Set a speed (m/s), heading (rad, map) and depth (m, positive down) reference."""
        raise ValueError(f'{self.platform} {self.name} does not take speed/heading references')

    def step(self, t: float, dt: float, flow: FlowFunction) -> None:
        """Advance the vehicle from ``t`` to ``t + dt``."""
        raise NotImplementedError


@dataclass(frozen=True)
class DifferentialDriveGeometry:
    """Wheel geometry and limits of a Khepera (thesis Chapter 5).

    Attributes
    ----------
    wheel_base : float
        m, distance between the wheel contact points (K-III 8.41 cm, K-IV 10.54 cm).
    wheel_diameter : float
        m (K-III 41 mm, K-IV 42 mm).
    max_wheel_speed : float
        m/s, wheel rim speed limit. Not in the thesis: K-Team datasheet orders of magnitude
        (K-III 0.5 m/s, K-IV 0.8 m/s); override per robot with ``max_wheel_speed``.
    pulses_per_mm : float
        encoder resolution (K-III ~22, K-IV ~147.4 pulses per mm of wheel travel).
    radius : float
        m, body radius (K-III 13 cm diameter, K-IV 14.08 cm).
    height : float
        m, body height with the sensor stack (approximate, for IR occlusion).
    """

    wheel_base: float
    wheel_diameter: float
    max_wheel_speed: float
    pulses_per_mm: float
    radius: float
    height: float


KHEPERA3 = DifferentialDriveGeometry(0.0841, 0.041, 0.5, 22.0, 0.065, 0.12)
KHEPERA4 = DifferentialDriveGeometry(0.1054, 0.042, 0.8, 147.4, 0.0704, 0.12)


class DifferentialDrive(Vehicle):
    """Khepera differential drive commanded by (v, omega), with wheel-speed limits.

    The commanded twist becomes wheel speeds ``v -/+ omega * L / 2``; if either exceeds the
    limit both are scaled by the same factor (the path curvature is kept). Over a step the
    wheel speeds are constant, so the robot moves on an exact circular arc. Wheel travel is
    accumulated for :meth:`wheel_increments`, quantised to encoder pulses when
    ``quantise_encoders`` is true.

    Parameters
    ----------
    name, platform, pose :
        see :class:`Vehicle`.
    geometry : DifferentialDriveGeometry
        wheel base, wheel size and limits.
    quantise_encoders : bool
        quantise wheel increments to whole encoder pulses.
    """

    accepts_twist = True
    has_wheel_encoders = True

    def __init__(self, name: str, platform: str, pose: Sequence[float],
                 geometry: DifferentialDriveGeometry, quantise_encoders: bool = True) -> None:
        super().__init__(name, platform, pose, geometry.radius, geometry.height)
        self.geometry = geometry
        self.quantise_encoders = bool(quantise_encoders)
        self._wheel_cmd = (0.0, 0.0)
        self._travel = np.zeros(2)          # true wheel travel since start, m
        self._reported = np.zeros(2)        # travel already reported, m (pulse-quantised)

    def wheel_speeds(self, v: float, omega: float) -> Tuple[float, float]:
        """Return saturated (left, right) wheel speeds in m/s for a (v, omega) command."""
        half = 0.5 * self.geometry.wheel_base
        left, right = v - omega * half, v + omega * half
        peak = max(abs(left), abs(right))
        limit = self.geometry.max_wheel_speed
        if peak > limit:
            left, right = left * limit / peak, right * limit / peak
        return left, right

    def command_twist(self, v: float, omega: float, vz: float = 0.0) -> None:
        """Set (v m/s, omega rad/s); vz is ignored by ground robots."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f'{self.name}: twist command must be finite, got ({v}, {omega})')
        self._wheel_cmd = self.wheel_speeds(float(v), float(omega))

    def _integrate_planar(self, dt: float) -> None:
        left, right = self._wheel_cmd
        v = 0.5 * (left + right)
        omega = (right - left) / self.geometry.wheel_base
        x0, y0, yaw0 = self.x, self.y, self.yaw
        dtheta = omega * dt
        if abs(dtheta) < 1e-9:
            dx = v * dt * math.cos(yaw0 + 0.5 * dtheta)
            dy = v * dt * math.sin(yaw0 + 0.5 * dtheta)
        else:
            radius = v / omega                                   # exact arc
            dx = radius * (math.sin(yaw0 + dtheta) - math.sin(yaw0))
            dy = -radius * (math.cos(yaw0 + dtheta) - math.cos(yaw0))
        self.x, self.y = x0 + dx, y0 + dy
        self.yaw = wrap_angle(yaw0 + dtheta)
        travel, velocity = self._travel, self._velocity
        travel[0] += left * dt
        travel[1] += right * dt
        velocity[0] = dx / dt
        velocity[1] = dy / dt
        velocity[3] = omega

    def step(self, t: float, dt: float, flow: FlowFunction) -> None:
        """Move on the arc given by the current wheel speeds for ``dt`` s."""
        self._integrate_planar(dt)
        self._velocity[2] = 0.0

    def wheel_increments(self) -> Tuple[float, float]:
        """Return (left, right) wheel travel in m since the previous call."""
        if self.quantise_encoders:
            pulse = 1e-3 / self.geometry.pulses_per_mm
            counted = np.trunc(self._travel / pulse) * pulse
        else:
            counted = self._travel.copy()
        inc = counted - self._reported
        self._reported = counted
        return float(inc[0]), float(inc[1])


class FlyingProxy(DifferentialDrive):
    """Flying-robot proxy: a Khepera IV carried in 3D by the wind-tunnel traversing system.

    Horizontal motion is the Khepera IV differential drive (the traversing system follows the
    robot's (v, omega) commands, Chapter 20); the height follows ``vz`` with a speed limit and
    is clamped to the traversing system's range, 0.23-0.53 m (20.2).

    Parameters
    ----------
    name, platform, pose :
        see :class:`Vehicle`; the initial z is clamped into the range.
    z_limits : tuple of float
        m, (bottom, top) height of the traversing system.
    max_vertical_speed : float
        m/s, vertical speed limit (not given in the thesis; 0.1 m/s default).
    """

    has_navigation = True              # the traversing system's position (its height)

    def __init__(self, name: str, platform: str, pose: Sequence[float],
                 z_limits: Tuple[float, float] = (0.23, 0.53),
                 max_vertical_speed: float = 0.1, quantise_encoders: bool = True) -> None:
        lo, hi = float(z_limits[0]), float(z_limits[1])
        if not lo < hi:
            raise ValueError(f'{name}: z_limits must be (bottom, top) with bottom < top, got '
                             f'{z_limits!r}')
        pose = list(pose)
        pose[2] = min(max(float(pose[2]), lo), hi)
        super().__init__(name, platform, pose, KHEPERA4, quantise_encoders)
        self.z_limits = (lo, hi)
        self.max_vertical_speed = float(max_vertical_speed)
        self._vz_cmd = 0.0

    def command_twist(self, v: float, omega: float, vz: float = 0.0) -> None:
        """Set (v m/s, omega rad/s, vz m/s); vz saturates at the vertical speed limit."""
        super().command_twist(v, omega)
        if not math.isfinite(vz):
            raise ValueError(f'{self.name}: vz must be finite, got {vz}')
        self._vz_cmd = float(np.clip(vz, -self.max_vertical_speed, self.max_vertical_speed))

    def step(self, t: float, dt: float, flow: FlowFunction) -> None:
        """Move horizontally on the drive arc and vertically within the z limits."""
        self._integrate_planar(dt)
        z0 = self.z
        self.z = float(np.clip(self.z + self._vz_cmd * dt, *self.z_limits))
        self._velocity[2] = (self.z - z0) / dt


class Unicycle(Vehicle):
    """Unicycle kinematics of the simplified marine simulation (11.3-11.4).

    ``x_dot = v cos(psi), y_dot = v sin(psi)`` with speed and heading as inputs. With an
    infinite ``max_turn_rate`` the heading reference is applied at once, as in (11.4);
    otherwise it is approached at that rate. Twist commands integrate the yaw rate instead.

    Parameters
    ----------
    name, platform, pose :
        see :class:`Vehicle`.
    max_speed : float
        m/s, speed saturation.
    max_turn_rate : float
        rad/s, heading-rate limit (``inf`` = instantaneous heading, as in 11.4).
    drift_with_current : bool
        add the local current to the velocity (off by default: 11.4 has no current).
    """

    accepts_twist = True
    accepts_reference = True
    has_navigation = True
    has_modem = True

    def __init__(self, name: str, platform: str, pose: Sequence[float],
                 max_speed: float = 1.5, max_turn_rate: float = math.inf,
                 drift_with_current: bool = False) -> None:
        super().__init__(name, platform, pose, radius=0.5, height=0.3)
        self.max_speed = float(max_speed)
        self.max_turn_rate = float(max_turn_rate)
        self.drift_with_current = bool(drift_with_current)
        self._speed = 0.0
        self._heading_ref: Optional[float] = None
        self._omega = 0.0
        self._depth_ref = -self.z

    def command_reference(self, speed: float, heading: float, depth: float = 0.0) -> None:
        """Set the speed (m/s) and heading (rad) inputs of (11.4); depth is kinematic."""
        if not (math.isfinite(speed) and math.isfinite(heading) and math.isfinite(depth)):
            raise ValueError(f'{self.name}: reference must be finite')
        self._speed = float(np.clip(speed, -self.max_speed, self.max_speed))
        self._heading_ref = wrap_angle(float(heading))
        self._depth_ref = float(depth)

    def command_twist(self, v: float, omega: float, vz: float = 0.0) -> None:
        """Set the speed (m/s) and yaw rate (rad/s)."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f'{self.name}: twist command must be finite')
        self._speed = float(np.clip(v, -self.max_speed, self.max_speed))
        self._heading_ref = None
        self._omega = float(omega)

    def step(self, t: float, dt: float, flow: FlowFunction) -> None:
        """Integrate (11.4) for ``dt`` s."""
        yaw0 = self.yaw
        if self._heading_ref is None:
            self.yaw = wrap_angle(self.yaw + self._omega * dt)
        else:
            err = wrap_angle(self._heading_ref - self.yaw)
            max_turn = self.max_turn_rate * dt
            self.yaw = wrap_angle(self.yaw + float(np.clip(err, -max_turn, max_turn)))
        # (11.4) planar kinematics with the heading held over the step
        vx = self._speed * math.cos(self.yaw)
        vy = self._speed * math.sin(self.yaw)
        if self.drift_with_current:
            current = flow(np.array([[self.x, self.y, self.z]]), t)[0]
            vx, vy = vx + current[0], vy + current[1]
        self.x += vx * dt
        self.y += vy * dt
        z0 = self.z
        self.z = -self._depth_ref
        self._velocity[:] = (vx, vy, (self.z - z0) / dt, wrap_angle(self.yaw - yaw0) / dt)


@dataclass
class MedusaParams:
    """MEDUSA (mred) model parameters, from DSOR's farol simulator (docs/sources.md#medusa-model).

    Attributes
    ----------
    m_u, m_v, m_r : float
        (7.7)-(7.9) masses with added mass: 30 + 20 kg, 30 + 30 kg, 4.14 + 0.5 kg m^2.
    x_u, x_uu : float
        surge linear / quadratic damping magnitudes, d_u = x_u + x_uu |u| (7.11): 0, 27.5.
    y_v, y_vv : float
        sway damping, d_v = y_v + y_vv |v| (7.12): 55.1, 101.0.
    n_r, n_rr : float
        yaw damping, d_r = n_r + n_rr |r| (7.13): 4.14, 6.23.
    thruster_arm : float
        m, lateral thruster offset: tau_r = arm (T_right - T_left) (0.15).
    thruster_pole : float
        rad/s, first-order thruster pole (7.2115).
    thruster_delay : float
        s, pure thruster delay (0.345).
    thruster_dead_zone : float
        %, commands below are zero (8.6).
    thruster_gain : float
        RPM per % (45).
    thrust_coefficient : float
        N/RPM^2 (1.77778e-6): F = c RPM |RPM|, 36 N at 100 %.
    speed_kp, speed_ki : float
        surge PI gains, N/(m/s), N/m (6.034, 0.997; farol mred).
    speed_error_limit : float
        m/s, saturation of the surge error (0.2).
    max_speed_reference : float
        m/s (1.2; Ribeiro's speed loop limit).
    max_surge_force : float
        N, surge loop output limit (60).
    heading_kp, heading_ki, heading_kd : float
        yaw PID gains per rad (farol mred 0.25, 0.001, 0.2 per degree).
    heading_error_limit : float
        rad, yaw error saturation (60 deg).
    max_yaw_torque : float
        N m, yaw loop output limit (14).
    depth_time_constant : float
        s, first-order depth response (depth is kinematic; thesis 25 ignores depth dynamics).
    max_depth_rate : float
        m/s, depth rate limit.
    substep : float
        s, internal integration step (the thruster delay line runs at this rate).
    drift_with_current : bool
        add the local current to (7.1)-(7.2).
    """

    m_u: float = 50.0
    m_v: float = 60.0
    m_r: float = 4.64
    x_u: float = 0.0
    x_uu: float = 27.5
    y_v: float = 55.1
    y_vv: float = 101.0
    n_r: float = 4.14
    n_rr: float = 6.23
    thruster_arm: float = 0.15
    thruster_pole: float = 7.2115
    thruster_delay: float = 0.345
    thruster_dead_zone: float = 8.6
    thruster_gain: float = 45.0
    thrust_coefficient: float = 1.77778e-6
    speed_kp: float = 6.034
    speed_ki: float = 0.997
    speed_error_limit: float = 0.2
    max_speed_reference: float = 1.2
    max_surge_force: float = 60.0
    heading_kp: float = 0.25 * 180.0 / math.pi
    heading_ki: float = 0.001 * 180.0 / math.pi
    heading_kd: float = 0.2 * 180.0 / math.pi
    heading_error_limit: float = math.radians(60.0)
    max_yaw_torque: float = 14.0
    depth_time_constant: float = 5.0
    max_depth_rate: float = 0.3
    substep: float = 0.01
    drift_with_current: bool = True

    @property
    def max_thrust(self) -> float:
        """N, thrust of one thruster at 100 %."""
        rpm = 100.0 * self.thruster_gain
        return self.thrust_coefficient * rpm * rpm


class Medusa(Vehicle):
    """MEDUSA surface vehicle: 3-DOF dynamics (7.1-7.13), two thrusters, inner loops.

    The inner loops (speed PI with drag feed-forward, heading PID) run every internal substep
    and produce a surge force and yaw torque; the allocation splits them over the two
    thrusters (direction-preserving saturation at the maximum thrust), inverts the quadratic
    thrust curve to a % command, and the thruster model applies the dead zone, the pure delay
    and the first-order lag before converting back to force, as in the farol simulator.

    Parameters
    ----------
    name, platform, pose :
        see :class:`Vehicle`; z is minus the depth.
    params : MedusaParams
        model and controller parameters.
    """

    accepts_reference = True
    has_navigation = True
    has_modem = True

    def __init__(self, name: str, platform: str, pose: Sequence[float],
                 params: Optional[MedusaParams] = None) -> None:
        super().__init__(name, platform, pose, radius=0.52, height=0.5)
        self.p = params or MedusaParams()
        self.u = 0.0
        self.v = 0.0
        self.r = 0.0
        self._mode = 'idle'                  # 'idle' | 'reference' | 'thrusters'
        self._speed_ref = 0.0
        self._heading_ref = self.yaw
        self._depth_ref = -self.z
        self._open_loop = (0.0, 0.0)         # (left %, right %)
        self._speed_integral = 0.0
        self._heading_integral = 0.0
        # pure delay as a time-stamped line (independent of the integration step)
        self._delay: deque = deque()
        self._delayed = np.zeros(2)
        self._thruster_state = np.zeros(2)    # lagged % command (left, right)
        self.thrust = np.zeros(2)            # N, current thrust (left, right)

    # -- commands ----------------------------------------------------------------------
    def command_reference(self, speed: float, heading: float, depth: float = 0.0) -> None:
        """Set the inner-loop references: speed (m/s), heading (rad, map), depth (m, down)."""
        if not (math.isfinite(speed) and math.isfinite(heading) and math.isfinite(depth)):
            raise ValueError(f'{self.name}: reference must be finite')
        self._mode = 'reference'
        self._speed_ref = float(np.clip(speed, -self.p.max_speed_reference,
                                        self.p.max_speed_reference))
        self._heading_ref = wrap_angle(float(heading))
        self._depth_ref = float(depth)

    def command_thrusters(self, left_percent: float, right_percent: float) -> None:
        """Bypass the inner loops: set the thruster commands (%, saturated at +-100)."""
        self._mode = 'thrusters'
        self._open_loop = (float(np.clip(left_percent, -100, 100)),
                           float(np.clip(right_percent, -100, 100)))

    # -- model pieces ------------------------------------------------------------------
    def _percent_to_thrust(self, percent: np.ndarray) -> np.ndarray:
        rpm = np.clip(percent, -100.0, 100.0) * self.p.thruster_gain
        return self.p.thrust_coefficient * rpm * np.abs(rpm)

    def _thrust_to_percent(self, force: np.ndarray) -> np.ndarray:
        rpm = np.sign(force) * np.sqrt(np.abs(force) / self.p.thrust_coefficient)
        return rpm / self.p.thruster_gain

    def _inner_loops(self, dt: float) -> Tuple[float, float]:
        p = self.p
        # speed PI with feed-forward of the steady drag d_u(u_ref) u_ref (7.4, 7.11)
        d_ref = p.x_u + p.x_uu * abs(self._speed_ref)
        err = float(np.clip(self._speed_ref - self.u, -p.speed_error_limit,
                            p.speed_error_limit))
        tau_u = d_ref * self._speed_ref + p.speed_kp * err + p.speed_ki * self._speed_integral
        if abs(tau_u) < p.max_surge_force:          # conditional integration (anti-windup)
            self._speed_integral += err * dt
        tau_u = float(np.clip(tau_u, -p.max_surge_force, p.max_surge_force))
        # heading PID, derivative on the measured yaw rate
        e_psi = float(np.clip(wrap_angle(self._heading_ref - self.yaw),
                              -p.heading_error_limit, p.heading_error_limit))
        tau_r = p.heading_kp * e_psi + p.heading_ki * self._heading_integral - \
            p.heading_kd * self.r
        if abs(tau_r) < p.max_yaw_torque:
            self._heading_integral += e_psi * dt
        tau_r = float(np.clip(tau_r, -p.max_yaw_torque, p.max_yaw_torque))
        return tau_u, tau_r

    def _allocate(self, tau_u: float, tau_r: float) -> np.ndarray:
        """Split (tau_u N, tau_r N m) over (left, right) thrusters; return % commands."""
        arm = self.p.thruster_arm
        # tau_u = T_l + T_r, tau_r = arm (T_r - T_l)
        force = np.array([0.5 * tau_u - 0.5 * tau_r / arm, 0.5 * tau_u + 0.5 * tau_r / arm])
        peak = np.abs(force).max()
        if peak > self.p.max_thrust:                # keep the force direction
            force *= self.p.max_thrust / peak
        return self._thrust_to_percent(force)

    def _thrusters(self, command: np.ndarray, t: float, dt: float) -> np.ndarray:
        cmd = np.clip(command, -100.0, 100.0)
        cmd = np.where(np.abs(cmd) < self.p.thruster_dead_zone, 0.0, cmd)
        # the command issued at t acts from t + delay (farol: a delay line of round(d / Ts))
        self._delay.append((t + self.p.thruster_delay, cmd))
        while self._delay and self._delay[0][0] <= t + 1e-9:
            self._delayed = self._delay.popleft()[1]
        delayed = self._delayed
        a = math.exp(-self.p.thruster_pole * dt)
        self._thruster_state = a * self._thruster_state + (1.0 - a) * delayed
        self.thrust = self._percent_to_thrust(self._thruster_state)
        return self.thrust

    def _substep(self, t: float, dt: float, flow: FlowFunction) -> None:
        p = self.p
        if self._mode == 'reference':
            command = self._allocate(*self._inner_loops(dt))
        elif self._mode == 'thrusters':
            command = np.array(self._open_loop)
        else:
            command = np.zeros(2)
        t_left, t_right = self._thrusters(command, t, dt)
        tau_u = t_left + t_right
        tau_r = p.thruster_arm * (t_right - t_left)
        u, v, r = self.u, self.v, self.r
        d_u = p.x_u + p.x_uu * abs(u)                    # (7.11)
        d_v = p.y_v + p.y_vv * abs(v)                    # (7.12)
        d_r = p.n_r + p.n_rr * abs(r)                    # (7.13)
        m_uv = p.m_u - p.m_v                             # (7.10)
        u_dot = (tau_u + p.m_v * v * r - d_u * u) / p.m_u        # (7.4)
        v_dot = (-p.m_u * u * r - d_v * v) / p.m_v              # (7.5)
        r_dot = (tau_r + m_uv * u * v - d_r * r) / p.m_r        # (7.6)
        self.u, self.v, self.r = u + u_dot * dt, v + v_dot * dt, r + r_dot * dt
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        vx = self.u * c - self.v * s                     # (7.1)
        vy = self.u * s + self.v * c                     # (7.2)
        if p.drift_with_current:
            current = flow(np.array([[self.x, self.y, self.z]]), t)[0]
            vx, vy = vx + current[0], vy + current[1]
        self.x += vx * dt
        self.y += vy * dt
        self.yaw = wrap_angle(self.yaw + self.r * dt)    # (7.3)
        # depth: first-order, rate-limited (the thesis ignores depth dynamics, 25.1)
        depth = -self.z
        rate = float(np.clip((self._depth_ref - depth) / p.depth_time_constant,
                             -p.max_depth_rate, p.max_depth_rate))
        self.z = -(depth + rate * dt)
        self._velocity[:] = (vx, vy, -rate, self.r)

    def step(self, t: float, dt: float, flow: FlowFunction) -> None:
        """Integrate the dynamics for ``dt`` s in substeps of at most ``params.substep``."""
        n = max(1, int(math.ceil(dt / self.p.substep - 1e-9)))
        h = dt / n
        for k in range(n):
            self._substep(t + k * h, h, flow)


PLATFORMS = ('khepera3', 'khepera4', 'flyer', 'medusa', 'unicycle')
#: platform -> vehicle class; the capabilities (``accepts_twist``, ``has_navigation`` ...) are
#: class attributes, so they can be read before a vehicle exists
PLATFORM_CLASSES = {'khepera3': DifferentialDrive, 'khepera4': DifferentialDrive,
                    'flyer': FlyingProxy, 'medusa': Medusa, 'unicycle': Unicycle}


def make_vehicle(name: str, platform: str, pose: Sequence[float], options: Optional[dict] = None):
    """Build a vehicle from its platform name and per-robot options (see :func:`_make`).

    Raises
    ------
    ValueError
        naming the robot and the offending option or field.
    """
    try:
        return _make(name, platform, pose, options)
    except ValueError as exc:
        if str(exc).startswith(('robot ', 'vehicle ')):
            raise
        raise ValueError(f'robot {name} ({platform}): malformed options {options!r}: '
                         f'{exc}') from exc
    except TypeError as exc:
        raise ValueError(f'robot {name} ({platform}): malformed options {options!r}: '
                         f'{exc}') from exc


def _make(name: str, platform: str, pose: Sequence[float], options: Optional[dict] = None):
    """Build a vehicle from its platform name and per-robot options.

    Parameters
    ----------
    name : str
        vehicle id.
    platform : str
        one of ``khepera3``, ``khepera4``, ``flyer``, ``medusa``, ``unicycle``.
    pose : sequence of 4 float
        (x, y, z, yaw), m and rad.
    options : dict, optional
        per-platform options: Kheperas ``max_wheel_speed``, ``quantise_encoders``; flyer
        ``z_limits``, ``max_vertical_speed``; MEDUSA any :class:`MedusaParams` field; unicycle
        ``max_speed``, ``max_turn_rate``, ``drift_with_current``.
    """
    options = dict(options or {})

    def take(allowed):
        unknown = set(options) - set(allowed)
        if unknown:
            raise ValueError(f'robot {name} ({platform}): unknown option(s) {sorted(unknown)}; '
                             f'allowed: {sorted(allowed)}')
        return options

    if platform in ('khepera3', 'khepera4'):
        opts = take({'max_wheel_speed', 'quantise_encoders'})
        geometry = KHEPERA3 if platform == 'khepera3' else KHEPERA4
        if 'max_wheel_speed' in opts:
            geometry = DifferentialDriveGeometry(**{**geometry.__dict__,
                                                    'max_wheel_speed':
                                                    float(opts['max_wheel_speed'])})
        return DifferentialDrive(name, platform, pose, geometry,
                                 bool(opts.get('quantise_encoders', True)))
    if platform == 'flyer':
        opts = take({'z_limits', 'max_vertical_speed', 'quantise_encoders'})
        return FlyingProxy(name, platform, pose, tuple(opts.get('z_limits', (0.23, 0.53))),
                           float(opts.get('max_vertical_speed', 0.1)),
                           bool(opts.get('quantise_encoders', True)))
    if platform == 'medusa':
        allowed = set(MedusaParams.__dataclass_fields__)
        opts = take(allowed)
        return Medusa(name, platform, pose, MedusaParams(**opts))
    if platform == 'unicycle':
        opts = take({'max_speed', 'max_turn_rate', 'drift_with_current'})
        return Unicycle(name, platform, pose, float(opts.get('max_speed', 1.5)),
                        float(opts.get('max_turn_rate', math.inf)),
                        bool(opts.get('drift_with_current', False)))
    raise ValueError(f'robot {name}: unknown platform {platform!r}; known: {list(PLATFORMS)}')
