"""Single-robot baseline plume tracers, ROS-free, seeded, time as an input.

Three reference behaviours for one Khepera with the same wind and odour sensors as the
formation, written clean-room from the published descriptions (no code was copied):

``surge_cast``
    Lochmatter & Martinoli's crosswind-surge ("surge-cast") algorithm: upwind surge while in
    the plume; on loss (no odour above the threshold for ``lost_time``) lock the wind
    direction and cast crosswind [1]_, [2]_, [4]_. Here the cast is an expanding zig-zag about
    the loss point (first leg ``cast_distance`` to a seeded random side, then back past the
    loss point, each leg's amplitude ``cast_growth`` times ``cast_distance`` larger, up to
    ``cast_max_amplitude``). Before the first detection the robot casts the same way from its
    start (plume finding).
``casting``
    the counter-turning "casting" algorithm of the same comparison [1]_, [2]_ (moth-inspired,
    [3]_, [5]_): move upwind at ``casting_angle`` to one side of the wind; on losing the plume
    turn to the same angle on the other side. If the plume is not met again within the current
    leg's crosswind amplitude (expanding as above) turn anyway.
``upwind``
    pure anemotaxis, the surge component of [1]_ alone: wait until odour is first detected,
    then go upwind along the estimated wind for ever.

Every controller sees only what a robot sees: the wind direction in its own frame (the
direction the flow comes from, as in (17.1); simulated by the (7.14) sensor model), its
baseline-corrected odour reading, and a dead-reckoned pose from its wheel encoders. The wind
direction is turned into the odometry frame and low-pass filtered on the unit circle (time
constant ``wind_time_constant``). The command is (v, omega) for the differential drive, shaped
like (17.12)-(17.13).

Two forms of the same controller (they agree exactly when the inputs coincide):

- functional, one call per control period: :meth:`BaselineController.step` ``(t,
  wind_direction, odour, pose)``;
- event-driven, as the ROS node and the headless runner feed it: :class:`BaselineCore`
  takes every reading when it arrives (:meth:`~BaselineCore.add_wind`,
  :meth:`~BaselineCore.add_odour`, :meth:`~BaselineCore.add_odometry`) and
  :meth:`~BaselineCore.step` ``(t)`` once per control period returns the command. A detection
  between two control periods is kept with its own time stamp, so a 20 Hz odour stream is
  not sub-sampled by a 10 Hz controller.

Deviations and choices (not in the thesis or the papers): the cast amplitude schedule, the
casting angle (45 deg, within the 30-45 deg of moth models [5]_), the detection threshold (50
sensor units, the tracer's ``finding_threshold``) and the loss delay (1 s) are ours; the
"random exploration after two casts" of the MAPIR implementation [4]_ is replaced by the
continued expanding, bounded zig-zag so the baseline stays deterministic given its seed.

References
----------
.. [1] T. Lochmatter and A. Martinoli, "Tracking an odor plume in a laminar wind field with
   bio-inspired algorithms", ISER 2008, Springer STAR vol. 54, pp. 473-482 (surge-cast
   compared with casting and surge-spiral in the wind tunnel).
.. [2] T. Lochmatter and A. Martinoli, "Theoretical analysis of three bio-inspired plume
   tracking algorithms", ICRA 2009, pp. 2661-2668; and T. Lochmatter, PhD thesis 4628,
   EPFL, 2010 (the thesis's reference [16]).
.. [3] W. Li, J. A. Farrell, S. Pang and R. M. Arrieta, "Moth-inspired chemical plume tracing
   on an autonomous underwater vehicle", IEEE T-RO 22(2), 2006; J. A. Farrell, S. Pang and
   W. Li, IEEE J. Oceanic Eng. 30(2), 2005 (the thesis's [81]: an offset angle to up-flow
   and a plume reacquisition manoeuvre).
.. [4] MAPIRlab GasSourceLocalization, ``SurgeCast`` (described only, GPLv3, not copied):
   the wind direction is locked at the start of the cast; crosswind casts of 1 m then 2 m.
.. [5] A. Liberzon et al., mothpy (moth navigator models, casting angle 30-45 deg).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from formation_control.core.checks import odour_problem, wheels_problem, wind_problem
from formation_control.core.modes import MODE_FINDING, MODE_PARKED, MODE_TRACING
from formation_control.core.records import Status
from plume_common.angles import wrap_angle
from plume_common.guards import finite, RejectCounter
from plume_common.odometry import DeadReckoning

METHODS = ('surge_cast', 'casting', 'upwind')

#: behaviour of a baseline -> TracerStatus mode it is reported as (the launcher's monitor and
#: the world's lockstep read ``tracer/status``): waiting for the first detection is parked
#: (as the tracer's ``park_until_odour``); searching before the first detection and casting
#: after a loss are plume (re-)finding; surging or going upwind in the plume is tracing.
STATUS_MODES = {'wait': MODE_PARKED, 'search': MODE_FINDING, 'cast': MODE_FINDING,
                'surge': MODE_TRACING, 'upwind': MODE_TRACING, 'in_plume': MODE_TRACING}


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


#: node-level settings of a baseline robot that are not controller gains:
#: name -> (default, unit / meaning). The ROS node declares them next to every
#: :class:`BaselineParams` field; :func:`baseline_from_parameters` reads the same names.
NODE_PARAMETERS: Dict[str, Tuple[Any, str]] = {
    'method': ('surge_cast', "baseline behaviour: 'surge_cast', 'casting' or 'upwind'"),
    'control_period': (0.1, 's, control cycle'),
    'axle_length': (0.0841, 'm, wheel base for dead reckoning, l of (17.1) (Khepera III)'),
    'seed': (0, "seed of the controller's own choices (first cast side); the launcher gives "
                'every robot mission seed + 1000 (1 + index)'),
    'robot_id': ('', 'id of this robot (default: the namespace)'),
}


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
        self._last_wind_t: Optional[float] = None
        self.last_detection_t: Optional[float] = None
        self.detections = 0

    # -- sensing -------------------------------------------------------------------------
    def add_wind(self, t: float, wind_direction: float, yaw: float) -> float:
        """Low-pass the upwind heading (odometry frame) on the unit circle; return it.

        Parameters
        ----------
        t : float
            s, time of the reading.
        wind_direction : float
            rad, direction the wind comes from in the robot frame (17.1).
        yaw : float
            rad, dead-reckoned heading of the robot when the reading was taken.
        """
        # the flow comes from here: robot-frame direction rotated by the yaw is upwind
        heading = wrap_angle(yaw + wind_direction)
        unit = np.array([math.cos(heading), math.sin(heading)])
        if self._last_wind_t is None or self.upwind_heading is None:
            self._wind_vec = unit
        else:
            # first-order low-pass of the unit vector, exact for a step of dt (our choice;
            # the tracer uses the Kalman filter of (17.1)-(17.2) instead)
            dt = max(t - self._last_wind_t, 0.0)
            tau = self.params.wind_time_constant
            gain = 1.0 if tau <= 0 else 1.0 - math.exp(-dt / tau)
            self._wind_vec = self._wind_vec + gain * (unit - self._wind_vec)
        if np.hypot(*self._wind_vec) > 1e-9:
            self.upwind_heading = math.atan2(self._wind_vec[1], self._wind_vec[0])
        else:
            self.upwind_heading = heading
        self._last_wind_t = t
        return self.upwind_heading

    def add_odour(self, t: float, odour: float) -> bool:
        """Record a detection at ``t`` (s); return True if the plume counts as present."""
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

        The shape of (17.12)-(17.13) for a unit urge along ``desired_heading``: v = speed *
        u_x = speed * cos(error), limited to forward motion (0 beyond 90 deg, so the robot
        turns on the spot rather than driving away from the goal), and omega saturated at
        ``max_angular_speed``. Deviation: omega is proportional to the heading error itself,
        not to u_y = sin(error), so a robot facing away from the goal still turns at full rate.
        """
        p = self.params
        error = wrap_angle(desired_heading - yaw)
        # (17.13) saturated turn rate
        omega = float(np.clip(p.heading_gain * error, -p.max_angular_speed, p.max_angular_speed))
        # (17.12) 0 <= v
        v = (p.speed if speed is None else speed) * max(0.0, math.cos(error))
        return v, omega

    def control(self, t: float, pose: Sequence[float]) -> Tuple[float, float]:
        """Return the command (v m/s, omega rad/s) at ``t`` from the readings added so far.

        Parameters
        ----------
        t : float
            s, control time.
        pose : sequence of 3 float
            (x m, y m, yaw rad) dead-reckoned in the odometry frame.

        Returns
        -------
        tuple of float
            (v m/s, omega rad/s); (0, 0) until a wind reading has arrived.
        """
        if self.upwind_heading is None:
            return 0.0, 0.0
        x, y, yaw = (float(v) for v in pose)
        return self._control(t, self.in_plume(t), self.upwind_heading, np.array([x, y]), yaw)

    def step(self, t: float, wind_direction: float, odour: float,
             pose: Sequence[float]) -> Tuple[float, float]:
        """Run one control cycle with one wind and one odour reading taken at ``t``.

        Equivalent to :meth:`add_wind`, :meth:`add_odour` and :meth:`control` at ``t``.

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
        self.add_wind(t, wind_direction, float(pose[2]))
        self.add_odour(t, odour)
        return self.control(t, pose)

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
    origin line after the first (our schedule; MAPIR's 1 m then 2 m casts [4] are d = 1 m,
    g = 1 for two legs).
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
        """Return the crosswind amplitude (m) of leg ``leg``."""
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
    """Surge upwind in the plume, cast crosswind (expanding zig-zag) when it is lost [1]."""

    method = 'surge_cast'

    def __init__(self, params: BaselineParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.mode = 'search'
        self.zigzag: Optional[_ZigZag] = None

    def _first_side(self) -> int:
        return 1 if self.rng.random() < 0.5 else -1

    def _control(self, t, present, upwind, position, yaw):
        if present:
            self.mode = 'surge'              # [1]: upwind surge while in the plume
            self.zigzag = None
            return self.steer(upwind, yaw)
        if self.zigzag is None:
            # plume lost (or never found): lock the wind at this instant and cast [1], [4]
            self.mode = 'cast' if self.last_detection_t is not None else 'search'
            self.zigzag = _ZigZag(position, upwind, self._first_side(), self.params)
        side = self.zigzag.update(position)
        # crosswind: 90 deg to the locked upwind heading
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
                    self.side = -self.side        # lost it: counter-turn [1], [3]
                    self.mode = 'cast'
                # bound this leg's crosswind excursion, measured from where the turn happened
                self.zigzag = _ZigZag(position, upwind, self.side, self.params)
            self.side = self.zigzag.update(position)
        self._was_present = present
        # upwind at an offset angle to one side of the wind [3]
        return self.steer(wrap_angle(upwind + self.side * self.params.casting_angle), yaw)


CONTROLLERS = {'surge_cast': SurgeCastController, 'casting': CastingController,
               'upwind': UpwindController}


def make_controller(method: str, params: Optional[BaselineParams] = None,
                    seed: int = 0) -> BaselineController:
    """Return the baseline controller ``method`` (one of :data:`METHODS`), seeded.

    Parameters
    ----------
    method : str
        ``'surge_cast'``, ``'casting'`` or ``'upwind'``.
    params : BaselineParams, optional
        gains (default :class:`BaselineParams`).
    seed : int
        the controller's stream is ``default_rng(SeedSequence([seed, 7]))``.

    Raises
    ------
    ValueError
        If ``method`` is unknown or a parameter is out of range.
    """
    if method not in CONTROLLERS:
        raise ValueError(f'unknown baseline {method!r}; known: {list(CONTROLLERS)}')
    return CONTROLLERS[method](params or BaselineParams(),
                               np.random.default_rng(np.random.SeedSequence([int(seed), 7])))


@dataclasses.dataclass
class BaselineOutput:
    """Result of one control cycle of :class:`BaselineCore`."""

    mode: int                   #: TracerStatus MODE_* the behaviour is reported as
    behaviour: str              #: the controller's own mode ('surge', 'cast', ...)
    linear_velocity: float      #: m/s, commanded v
    angular_velocity: float     #: rad/s, commanded omega
    status: Status              #: plume_msgs/TracerStatus; NaN where it does not apply


class BaselineCore:
    """One baseline robot, event-driven: readings in as they arrive, a command per period.

    Parameters
    ----------
    method : str
        one of :data:`METHODS`.
    params : BaselineParams
        controller gains.
    seed : int
        seed of the controller's own choices (see :func:`make_controller`).
    axle_length : float
        m, wheel base of the dead reckoning.
    robot_id : str
        name reported in the status.
    """

    def __init__(self, method: str, params: Optional[BaselineParams] = None, seed: int = 0,
                 axle_length: float = 0.0841, robot_id: str = '') -> None:
        self.method = method
        self.controller = make_controller(method, params, seed)
        self.params = self.controller.params
        self.odometry = DeadReckoning(axle_length)
        self.robot_id = robot_id
        self.last_odour = math.nan
        self.last_wind_direction = math.nan
        #: inputs accepted and rejected by reason (the node publishes it on /diagnostics)
        self.rejects = RejectCounter()

    def set_params(self, params: BaselineParams) -> None:
        """Replace the gains (validated first), also in a cast already under way."""
        params.validate()
        self.params = self.controller.params = params
        zigzag = getattr(self.controller, 'zigzag', None)
        if zigzag is not None:
            zigzag.params = params

    # Every input is checked first (formation_control.core.checks): one that is not finite or
    # implausible is dropped and its reason counted in ``rejects``; each returns that reason.
    def add_wind(self, direction: float, t: float) -> Optional[str]:
        """Take a wind reading: ``direction`` (rad, flow comes from, robot frame) at ``t`` s."""
        problem = wind_problem(direction)
        if self.rejects.check(problem):
            self.last_wind_direction = float(direction)
            self.controller.add_wind(t, float(direction), self.odometry.yaw)
        return problem

    def add_odour(self, value: float, t: float) -> Optional[str]:
        """Take an odour reading (sensor units, baseline-corrected) at ``t`` s."""
        problem = odour_problem(value)
        if self.rejects.check(problem):
            self.last_odour = float(value)
            self.controller.add_odour(t, float(value))
        return problem

    def add_odometry(self, left: float, right: float,
                     t: Optional[float] = None) -> Optional[str]:
        """Integrate wheel travel increments (m) since the previous call (``t`` unused)."""
        problem = wheels_problem(left, right)
        if self.rejects.check(problem):
            self.odometry.update(float(left), float(right))
        return problem

    def step(self, t: float) -> BaselineOutput:
        """Run the control cycle at ``t`` (s); return the command and the status.

        The command is finite by construction; a last guard turns one that is not into a stop
        (``output_not_finite``): the world's lockstep paces on the stamped commands.
        """
        v, omega = self.controller.control(t, self.odometry.pose)
        if not finite(v, omega):
            self.rejects.reject('output_not_finite')
            v, omega = 0.0, 0.0
        behaviour = self.controller.mode
        mode = STATUS_MODES.get(behaviour, MODE_PARKED)
        upwind = self.controller.upwind_heading
        wind_robot = math.nan if upwind is None else wrap_angle(upwind - self.odometry.yaw)
        # the formation quantities (scales 17.6-17.7, 20.4-20.6; class means 17.1.1, 19.2)
        # do not apply to one robot: left at their NaN default, as the heading reference
        status = Status(
            robot_id=self.robot_id,
            mode=mode,
            wind_direction=wind_robot,          # filtered, robot frame (17.1 convention)
            wind_direction_map=math.nan,        # odometry frame only: no map heading
            wind_speed=math.nan,                # the baselines use no wind speed
            # a sliding max filter of one sample: the latest reading
            max_filtered_odour=self.last_odour,
            linear_velocity=float(v),
            angular_velocity=float(omega),
            source_declared=False,
        )
        return BaselineOutput(mode, behaviour, float(v), float(omega), status)


def _coerce(name: str, value: Any, default: Any, where: str) -> Any:
    """Check one parameter value against the type of its default (ROS parameter typing)."""
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{where}.{name}: expected a number, got {value!r}')
        return float(value)
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f'{where}.{name}: expected an integer, got {value!r}')
        return int(value)
    if not isinstance(value, str):
        raise ValueError(f'{where}.{name}: expected a string, got {value!r}')
    return value


def params_from_mapping(values: Mapping[str, Any], where: str = 'parameters'
                        ) -> Tuple[BaselineParams, Dict[str, Any]]:
    """Split flat node parameters into validated :class:`BaselineParams` and node extras.

    Only the names the node declares are read (every :class:`BaselineParams` field and
    :data:`NODE_PARAMETERS`); other keys are ignored, as ``rcl`` ignores undeclared
    parameters of a parameter file. Absent names keep their defaults.

    Returns
    -------
    tuple
        ``(BaselineParams, extras)``, extras holding every :data:`NODE_PARAMETERS` key.

    Raises
    ------
    ValueError
        Naming ``where.<name>`` for a wrong type, an out-of-range gain or an unknown method.
    """
    core = {}
    for field in dataclasses.fields(BaselineParams):
        if field.name in values:
            core[field.name] = _coerce(field.name, values[field.name], field.default, where)
    extras = {}
    for name, (default, _doc) in NODE_PARAMETERS.items():
        extras[name] = (_coerce(name, values[name], default, where) if name in values
                        else default)
    params = BaselineParams(**core)
    try:
        params.validate()
    except ValueError as exc:
        raise ValueError(f'{where}.{exc}') from None
    if extras['method'] not in METHODS:
        raise ValueError(f"{where}.method: unknown baseline {extras['method']!r}; "
                         f'known: {list(METHODS)}')
    if not extras['control_period'] > 0:
        raise ValueError(f"{where}.control_period: must be > 0 s, got "
                         f"{extras['control_period']!r}")
    if not extras['axle_length'] > 0:
        raise ValueError(f"{where}.axle_length: must be > 0 m, got {extras['axle_length']!r}")
    return params, extras


def baseline_from_parameters(values: Mapping[str, Any], where: str = 'parameters',
                             robot_id: str = '') -> Tuple[BaselineCore, float]:
    """Build a :class:`BaselineCore` from the flat parameters of a ``baseline`` node.

    The same mapping a headless runner resolves from the mission's parameter files for node
    ``baseline`` (``/**`` values overlaid by ``/**/baseline``) gives the same robot as the
    ROS node.

    Parameters
    ----------
    values : mapping
        parameter name -> value (see :func:`params_from_mapping`).
    where : str
        prefix of error messages (file or node name).
    robot_id : str
        used when ``values`` has no non-empty ``robot_id``.

    Returns
    -------
    tuple
        ``(core, control_period s)``.
    """
    params, extras = params_from_mapping(values, where)
    return (BaselineCore(extras['method'], params, extras['seed'], extras['axle_length'],
                         extras['robot_id'] or robot_id),
            float(extras['control_period']))


class BaselineRunner:
    """The ``baseline`` node's callbacks and timer on a :class:`BaselineCore`, without ROS.

    For a headless runner that hands over the sensor rigs' samples (objects with the fields of
    the messages: ``direction`` of a WindReading, ``value`` of an OdourReading) as the node's
    subscriptions would, and steps the controller at its ``period`` as the node's timer does.
    Simulated odour readings are always used, as the node uses them (``TECHNOLOGY_SIMULATED``).

    Parameters
    ----------
    core : BaselineCore
        the robot's baseline.
    period : float
        s, control period (the node's ``control_period``).
    """

    share_topic = False           #: a single robot: nothing on ``/formation/share``

    def __init__(self, core: BaselineCore, period: float) -> None:
        self.core = core
        self.period = float(period)
        self.output: Optional[BaselineOutput] = None

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any], robot_id: str = '',
                        where: str = 'baseline') -> 'BaselineRunner':
        """Build it from the flat parameters of the ``baseline`` node.

        See :func:`baseline_from_parameters`; ``robot_id`` is used if the values name none.
        """
        core, period = baseline_from_parameters(values, where=where, robot_id=robot_id)
        return cls(core, period)

    def on_wind(self, sample: Any, t: float) -> None:
        """Take a wind sample (``sample.direction`` rad) received at ``t`` s."""
        self.core.add_wind(sample.direction, t)

    def on_odour(self, value: float, ready: bool, t: float) -> None:
        """Take an odour value (sensor units) received at ``t`` s once the baseline is ready."""
        if ready:
            self.core.add_odour(value, t)

    def on_wheels(self, left: float, right: float, t: float) -> None:
        """Take wheel travel increments (m) received at ``t`` s."""
        self.core.add_odometry(left, right, t)

    def step(self, t: float) -> Dict[str, Any]:
        """Run the control cycle at ``t`` s; return ``{'twist': (v, omega, 0), 'status'}``."""
        out = self.core.step(t)
        self.output = out
        return {'twist': (out.linear_velocity, out.angular_velocity, 0.0),
                'status': out.status}

    @property
    def mode(self) -> int:
        """Return the TracerStatus mode of the last cycle (parked before the first)."""
        return int(self.output.mode) if self.output is not None else MODE_PARKED

    @property
    def declared(self) -> bool:
        """A baseline never declares the source."""
        return False
