"""Single-robot baseline plume tracers, ROS-free, seeded, time as an input.

Three reference behaviours for one Khepera with the same wind and odour sensors as the
formation (``sensor_drivers.core.sim_models``), written clean-room from the descriptions in
``shared/facts/tracing-benchmarks.md`` (Lochmatter & Martinoli's definitions as summarised
there; no code was copied):

``surge_cast``
    upwind surge while in the plume; on loss (no odour above the threshold for ``lost_time``)
    lock the wind direction and cast crosswind in an expanding zig-zag about the loss point
    (first leg ``cast_distance`` to a seeded random side, then back past the loss point, each
    leg's amplitude ``cast_growth`` times ``cast_distance`` larger, up to
    ``cast_max_amplitude``). Before the first detection the robot casts the same way from its
    start (plume finding).
``casting``
    counter-turning: move upwind at ``casting_angle`` to one side of the wind; on losing the
    plume turn to the same angle on the other side. If the plume is not met again within the
    current leg's crosswind amplitude (expanding as above) turn anyway.
``upwind``
    wait until odour is first detected, then go upwind along the estimated wind for ever.

Every controller sees only what a robot sees: the wind direction in its own frame (7.14 sensor
model), its baseline-corrected odour reading, and a dead-reckoned pose from its wheel encoders.
The wind direction is turned into the odometry frame and low-pass filtered on the unit circle
(time constant ``wind_time_constant``). The command is (v, omega) for the differential drive.

Deviations and choices (not in the thesis or the facts): the cast amplitude schedule, the
casting angle (45 deg, within mothpy's 30-45 deg), the detection threshold (50 sensor units,
the tracer's ``finding_threshold``) and the loss delay (1 s) are ours; MAPIR's "random
exploration after two casts" is replaced by the continued expanding, bounded zig-zag so the
baseline stays deterministic given its seed.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

METHODS = ('surge_cast', 'casting', 'upwind')


def wrap_angle(angle: float) -> float:
    """Wrap an angle (rad) to (-pi, pi]."""
    wrapped = math.remainder(float(angle), 2.0 * math.pi)
    if wrapped <= -math.pi:
        wrapped += 2.0 * math.pi
    return wrapped


@dataclasses.dataclass
class BaselineParams:
    """Parameters shared by the baseline controllers (SI units, odour in sensor units).

    Attributes
    ----------
    speed : float
        m/s, nominal forward speed (the tracer's tunnel ``linear_gain``, 0.1 m/s).
    heading_gain : float
        1/s, omega = heading_gain * heading error.
    max_angular_speed : float
        rad/s, turn-rate limit (the tracer's ``max_angular_speed``).
    odour_threshold : float
        sensor units, a reading at or above this is a detection.
    lost_time : float
        s, no detection for this long after one means the plume is lost.
    wind_time_constant : float
        s, time constant of the circular low-pass filter on the upwind heading.
    cast_distance : float
        m, amplitude of the first cast leg (MAPIR 1 m in rooms; 0.5 m in the 3.5 m tunnel).
    cast_growth : float
        fraction of ``cast_distance`` added to the amplitude at every new leg.
    cast_max_amplitude : float
        m, amplitude cap of the zig-zag (stays inside the tunnel from the plume centre).
    casting_angle : float
        rad, angle to the upwind direction of the counter-turning legs.
    """

    speed: float = 0.1
    heading_gain: float = 2.0
    max_angular_speed: float = 1.0
    odour_threshold: float = 50.0
    lost_time: float = 1.0
    wind_time_constant: float = 1.0
    cast_distance: float = 0.5
    cast_growth: float = 0.5
    cast_max_amplitude: float = 1.5
    casting_angle: float = math.pi / 4

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first out-of-range field."""
        positive = ('speed', 'heading_gain', 'max_angular_speed', 'cast_distance',
                    'cast_max_amplitude')
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('lost_time', 'wind_time_constant', 'cast_growth', 'odour_threshold'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)!r}')
        if not 0 < self.casting_angle < math.pi / 2:
            raise ValueError(f'casting_angle must be in (0, pi/2) rad, got {self.casting_angle}')


class DeadReckoning:
    """Differential-drive odometry from wheel increments (odometry frame = start pose).

    Parameters
    ----------
    wheel_base : float
        m, distance between the wheels (Khepera III 0.0841 m).
    pose : sequence of 3 float
        (x m, y m, yaw rad) to start from (default the origin).
    """

    def __init__(self, wheel_base: float, pose: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        if not wheel_base > 0:
            raise ValueError(f'wheel_base must be > 0 m, got {wheel_base!r}')
        self.wheel_base = float(wheel_base)
        self.x, self.y, self.yaw = (float(v) for v in pose)

    def update(self, left: float, right: float) -> Tuple[float, float, float]:
        """Integrate (left, right) wheel travel in m; return the new (x, y, yaw)."""
        ds = 0.5 * (left + right)
        dyaw = (right - left) / self.wheel_base
        mid = self.yaw + 0.5 * dyaw
        self.x += ds * math.cos(mid)
        self.y += ds * math.sin(mid)
        self.yaw = wrap_angle(self.yaw + dyaw)
        return self.x, self.y, self.yaw


class BaselineController:
    """Common part of the baselines: wind filter, detection memory, heading control.

    Parameters
    ----------
    params : BaselineParams
        see the class.
    rng : numpy.random.Generator
        seeded stream for the controller's own choices (first cast side).
    """

    method = 'base'

    def __init__(self, params: BaselineParams, rng: np.random.Generator) -> None:
        params.validate()
        self.params = params
        self.rng = rng
        self.mode = 'search'
        self.upwind_heading: Optional[float] = None   # rad, odometry frame
        self._wind_vec = np.zeros(2)
        self._last_t: Optional[float] = None
        self.last_detection_t: Optional[float] = None
        self.detections = 0

    # -- sensing -------------------------------------------------------------------------
    def _update_wind(self, t: float, wind_direction: float, yaw: float) -> float:
        """Low-pass the upwind heading (odometry frame) on the unit circle; return it."""
        heading = wrap_angle(yaw + wind_direction)   # the flow comes from here: upwind
        unit = np.array([math.cos(heading), math.sin(heading)])
        if self._last_t is None or self.upwind_heading is None:
            self._wind_vec = unit
        else:
            dt = max(t - self._last_t, 0.0)
            tau = self.params.wind_time_constant
            gain = 1.0 if tau <= 0 else 1.0 - math.exp(-dt / tau)
            self._wind_vec = self._wind_vec + gain * (unit - self._wind_vec)
        if np.hypot(*self._wind_vec) > 1e-9:
            self.upwind_heading = math.atan2(self._wind_vec[1], self._wind_vec[0])
        else:
            self.upwind_heading = heading
        return self.upwind_heading

    def _update_odour(self, t: float, odour: float) -> bool:
        """Record a detection; return True if the plume counts as present at ``t``."""
        if odour >= self.params.odour_threshold:
            self.last_detection_t = t
            self.detections += 1
        return self.in_plume(t)

    def in_plume(self, t: float) -> bool:
        """Return True if a detection happened within ``lost_time`` before ``t`` (s)."""
        return (self.last_detection_t is not None
                and t - self.last_detection_t <= self.params.lost_time)

    # -- actuation -----------------------------------------------------------------------
    def steer(self, desired_heading: float, yaw: float, speed: Optional[float] = None
              ) -> Tuple[float, float]:
        """Return (v m/s, omega rad/s) turning towards ``desired_heading`` (rad).

        The forward speed falls with the cosine of the heading error and is zero beyond 90 deg,
        so the robot turns on the spot rather than driving away from the goal.
        """
        p = self.params
        error = wrap_angle(desired_heading - yaw)
        omega = float(np.clip(p.heading_gain * error, -p.max_angular_speed, p.max_angular_speed))
        v = (p.speed if speed is None else speed) * max(0.0, math.cos(error))
        return v, omega

    def step(self, t: float, wind_direction: float, odour: float,
             pose: Sequence[float]) -> Tuple[float, float]:
        """Run one control cycle.

        Parameters
        ----------
        t : float
            s, time of the readings.
        wind_direction : float
            rad, direction the wind comes from in the robot frame (7.14 model output).
        odour : float
            sensor units, baseline-corrected odour reading.
        pose : sequence of 3 float
            (x m, y m, yaw rad) dead-reckoned in the odometry frame.

        Returns
        -------
        tuple of float
            (v m/s, omega rad/s).
        """
        x, y, yaw = (float(v) for v in pose)
        upwind = self._update_wind(t, wind_direction, yaw)
        present = self._update_odour(t, odour)
        self._last_t = t
        return self._control(t, present, upwind, np.array([x, y]), yaw)

    def _control(self, t: float, present: bool, upwind: float, position: np.ndarray,
                 yaw: float) -> Tuple[float, float]:
        raise NotImplementedError


class UpwindController(BaselineController):
    """Wait for the first detection, then go upwind for ever (see the module docstring)."""

    method = 'upwind'

    def __init__(self, params: BaselineParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.mode = 'wait'

    def _control(self, t, present, upwind, position, yaw):
        if self.mode == 'wait':
            if self.last_detection_t is None:
                return 0.0, 0.0
            self.mode = 'upwind'
        return self.steer(upwind, yaw)


class _ZigZag:
    """Expanding crosswind zig-zag about an origin, on a locked upwind heading.

    Leg k goes to crosswind offset ``side_k * A_k`` from the origin, with
    ``A_k = min(d (1 + g k), A_max)`` and the side alternating, so every leg crosses the
    origin line after the first.
    """

    def __init__(self, origin: np.ndarray, upwind: float, first_side: int,
                 params: BaselineParams) -> None:
        self.origin = np.asarray(origin, float).copy()
        self.upwind = float(upwind)
        self.left = np.array([-math.sin(upwind), math.cos(upwind)])   # crosswind unit, left
        self.side = int(first_side)
        self.leg = 0
        self.params = params

    def amplitude(self, leg: int) -> float:
        p = self.params
        return min(p.cast_distance * (1.0 + p.cast_growth * leg), p.cast_max_amplitude)

    def offset(self, position: np.ndarray) -> float:
        """Return the crosswind offset (m, left positive) of ``position`` from the origin."""
        return float((np.asarray(position, float) - self.origin) @ self.left)

    def update(self, position: np.ndarray) -> int:
        """Advance the leg once its target is reached; return the current side (+1 left)."""
        if self.side * self.offset(position) >= self.amplitude(self.leg):
            self.leg += 1
            self.side = -self.side
        return self.side


class SurgeCastController(BaselineController):
    """Surge upwind in the plume, cast crosswind (expanding zig-zag) when it is lost."""

    method = 'surge_cast'

    def __init__(self, params: BaselineParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.mode = 'search'
        self.zigzag: Optional[_ZigZag] = None

    def _first_side(self) -> int:
        return 1 if self.rng.random() < 0.5 else -1

    def _control(self, t, present, upwind, position, yaw):
        if present:
            self.mode = 'surge'
            self.zigzag = None
            return self.steer(upwind, yaw)
        if self.zigzag is None:
            # plume lost (or never found): lock the wind at this instant and start casting
            self.mode = 'cast' if self.last_detection_t is not None else 'search'
            self.zigzag = _ZigZag(position, upwind, self._first_side(), self.params)
        side = self.zigzag.update(position)
        return self.steer(wrap_angle(self.zigzag.upwind + side * math.pi / 2), yaw)


class CastingController(BaselineController):
    """Counter-turning upwind at +/- ``casting_angle``; turn on loss or at the leg amplitude."""

    method = 'casting'

    def __init__(self, params: BaselineParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.mode = 'search'
        self.side = 1 if rng.random() < 0.5 else -1
        self.zigzag: Optional[_ZigZag] = None
        self._was_present = False

    def _control(self, t, present, upwind, position, yaw):
        if present:
            self.mode = 'in_plume'
            self.zigzag = None
        else:
            if self._was_present or self.zigzag is None:
                if self._was_present:
                    self.side = -self.side        # lost it: counter-turn
                    self.mode = 'cast'
                # bound this leg's crosswind excursion, measured from where the turn happened
                self.zigzag = _ZigZag(position, upwind, self.side, self.params)
            self.side = self.zigzag.update(position)
        self._was_present = present
        return self.steer(wrap_angle(upwind + self.side * self.params.casting_angle), yaw)


CONTROLLERS = {'surge_cast': SurgeCastController, 'casting': CastingController,
               'upwind': UpwindController}


def make_controller(method: str, params: Optional[BaselineParams] = None,
                    seed: int = 0) -> BaselineController:
    """Return the baseline controller ``method`` (one of :data:`METHODS`), seeded."""
    if method not in CONTROLLERS:
        raise ValueError(f'unknown baseline {method!r}; known: {list(CONTROLLERS)}')
    return CONTROLLERS[method](params or BaselineParams(),
                               np.random.default_rng(np.random.SeedSequence([int(seed), 7])))


class BaselineAgent:
    """HeadlessRunner component: one Khepera sensing the world and running a baseline.

    Every ``period`` s it samples the wind sensor (true flow at the robot, true yaw, 7.14
    noise), feeds the true concentration through the odour sensor model and the baseline
    subtractor, integrates the wheel encoders, runs the controller and commands the twist.

    Parameters
    ----------
    name : str
        robot name in the world.
    controller : BaselineController
        the behaviour.
    wind_model, odour_model, baseline :
        ``sensor_drivers.core.sim_models`` objects (``WindSensorModel``,
        ``OdourSensorModel``, ``BaselineSubtractor``).
    wheel_base : float
        m, for dead reckoning (Khepera III 0.0841 m).
    period : float
        s, control period (0.1 s as the tracer's ``control_period``).
    """

    def __init__(self, name: str, controller: BaselineController, wind_model, odour_model,
                 baseline, wheel_base: float = 0.0841, period: float = 0.1) -> None:
        self.name = name
        self.controller = controller
        self.wind_model = wind_model
        self.odour_model = odour_model
        self.baseline = baseline
        self.odometry = DeadReckoning(wheel_base)
        self.period = float(period)
        self.last_command: Tuple[float, float] = (0.0, 0.0)
        self.status: Dict[str, object] = {}

    def step(self, t: float, world) -> None:
        """Sense, decide and command once at sim time ``t`` (s)."""
        pose = world.pose(self.name)
        point = pose[:3].reshape(1, 3)
        flow = world.flow(point)[0]
        wind_direction, _speed = self.wind_model.sample(flow[:2], float(pose[3]))
        raw = self.odour_model.update(float(world.concentration(point)[0]), t)
        odour, _air, _ready = self.baseline.update(raw, t)
        odo = self.odometry.update(*world.wheel_increments(self.name))
        v, omega = self.controller.step(t, wind_direction, odour, odo)
        world.command_twist(self.name, v, omega)
        self.last_command = (v, omega)
        self.status = {'mode': self.controller.mode, 'odour': odour}
