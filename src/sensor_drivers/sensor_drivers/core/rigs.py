"""Sensor rigs: one ROS-free object per simulated device, shared by the graph and headless.

A rig is the simulated device a ``sim_*_node`` wraps: a frozen parameters dataclass whose fields
are exactly the node's ROS parameters (minus ``robot_id``, ``seed`` and ``diagnostic_period``,
which only concern the node), a ``period`` (s, ``1 / rate``) and ``sample(...)``, which takes
the world's truth and the sample time and returns a small dataclass. The physics is in
:mod:`sensor_drivers.core.sim_models` (the rigs compose those models); the truth comes from the
world (``plume_sim.core.world.World``):

=============== ========================================================================
rig             truth it samples
=============== ========================================================================
wind            flow at the robot (map frame, direction it blows TO) and the robot's yaw
odour           concentration at the robot's odour sensor (``World.odour_concentration``)
range_bearing   own and neighbours' poses, and the world's line of sight between robots
salinity        salinity at the probe
gps_compass     pose
=============== ========================================================================

Build a rig from parameter values (what a node's parameter file gives it) with
:func:`make_rig`, drawing from the node's stream
``driver_generator(seed, robot_id, DRIVER_NODE_NAMES[sensor])`` so a headless runner gets the
very noise samples of the ROS graph. The acoustic modem's rig is
:class:`sensor_drivers.core.modem.SimModemCore` (no noise of its own; the world's medium has it),
built from :class:`ModemRigParams` by :func:`make_modem`.
"""

from __future__ import annotations

import array
import dataclasses
import difflib
import math
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Sequence, Tuple, Type, Union

import numpy as np

from sensor_drivers.core.modem import SimModemCore
from sensor_drivers.core.sim_models import (BaselineSubtractor, GpsCompassModel,
                                            OdourSensorModel, RangeBearingModel,
                                            SalinityProbeModel, WindSensorModel)

#: parameters every sim driver node declares (itself, or rclpy for it) that are no part of the
#: device: accepted and ignored by :func:`params_from_values`, so a node's parameter block can
#: be passed as is
NODE_ONLY_PARAMETERS = frozenset({'robot_id', 'seed', 'diagnostic_period', 'use_sim_time',
                                  'start_type_description_service'})


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class WindRigParams:
    """Simulated anemometer (node ``wind_driver``).

    Attributes
    ----------
    rate : float
        Hz, sample rate.
    sigma_axis : float
        m/s, sigma_a of the Gaussian noise on each flow axis (7.14).
    sigma_direction : float
        rad, extra directional noise sigma_d of the real board (5-8 deg, 5.3.1); 0 = none.
    direction_bias : float
        rad, constant direction error of a biased board (Fig 18.12); 0 = none.
    direction_drift_sigma : float
        rad, stationary sigma of a slow (Ornstein-Uhlenbeck) direction error; 0 = none.
    direction_drift_tau : float
        s, correlation time of that error.
    """

    rate: float = 10.0
    sigma_axis: float = 0.1
    sigma_direction: float = 0.0
    direction_bias: float = 0.0
    direction_drift_sigma: float = 0.0
    direction_drift_tau: float = 10.0


@dataclass(frozen=True)
class OdourRigParams:
    """Simulated MiCS-5521 VOC board (node ``odour_driver``).

    The point where the concentration is taken (the sensor height above the base frame) is a
    vehicle property of the world (``odour_sensor_height``), not of the rig: the world is the
    one place that evaluates (7.17).

    Attributes
    ----------
    rate : float
        Hz, sample rate.
    rise_90 : float
        s, response time to 90 % of a step (5.3.2).
    decay_10 : float
        s, recovery time to 10 % (5.3.2).
    baseline : float
        sensor units, additive clean-air offset.
    noise : float
        sensor units, standard deviation of additive Gaussian noise.
    gain : float
        sensor units per world concentration unit.
    baseline_window : float
        s, start-up baseline averaging window (5.3.2; 180 s on hardware, 0 = none).
    baseline_before_start : bool
        take the start-up baseline in clean air during the ``baseline_window`` s before
        t = 0 (as the trials did before each run), so readings are ready at once.
    exponent : float
        response exponent, ``gain * c**exponent`` (1 = linear).
    drift_std : float
        sensor units per sqrt(s), random-walk drift of the clean-air baseline.
    drift_rate : float
        sensor units per s, linear drift of the baseline.
    saturation : float
        sensor units, full scale of the raw reading (0 = no clipping).
    quantum : float
        sensor units, converter resolution (0 = continuous).
    """

    rate: float = 20.0
    rise_90: float = 0.13
    decay_10: float = 0.41
    baseline: float = 0.0
    noise: float = 0.0
    gain: float = 1.0
    baseline_window: float = 0.0
    baseline_before_start: bool = False
    exponent: float = 1.0
    drift_std: float = 0.0
    drift_rate: float = 0.0
    saturation: float = 0.0
    quantum: float = 0.0


@dataclass(frozen=True)
class RangeBearingRigParams:
    """Simulated IR relative range-and-bearing board (node ``range_bearing_driver``, 5.3.3).

    Occlusion is not a parameter: it is the world's line of sight (vehicle cylinders), passed
    to :meth:`RangeBearingRig.sample`.

    Attributes
    ----------
    rate : float
        Hz, board cycle (10 Hz; 5 Hz in the tunnel trials).
    range_rel_sigma : float
        relative standard deviation of the range (0.1 = 10 %).
    bearing_sigma : float
        rad, standard deviation of the bearing.
    elevation_sigma : float
        rad, standard deviation of the elevation (3D boards).
    max_range : float
        m, detection limit; 0 = unlimited.
    emitter_bias_ids : tuple of str
        emitters with a power bias (17.2.1); empty ids are ignored (ROS string arrays cannot
        be empty, hence the default ``('',)``).
    emitter_bias_factors : tuple of float
        multiplicative range factor of each id (< 1: seen closer); extra factors are ignored.
    """

    rate: float = 10.0
    range_rel_sigma: float = 0.1
    bearing_sigma: float = 0.15
    elevation_sigma: float = 0.0
    max_range: float = 0.0
    emitter_bias_ids: Tuple[str, ...] = ('',)
    emitter_bias_factors: Tuple[float, ...] = (1.0,)


@dataclass(frozen=True)
class SalinityRigParams:
    """Simulated conductivity probe (node ``salinity_driver``, 24.1, 25.1).

    Attributes
    ----------
    rate : float
        Hz, sample rate.
    sigma : float
        ppt, noise scale (25.1: 0.1 ppt).
    tau : float
        s, first-order lag; 0 = instant (24.1).
    noise : str
        ``half_normal`` (25.1) or ``gaussian``.
    ambient : float
        ppt, saturation of the half-normal noise.
    """

    rate: float = 10.0
    sigma: float = 0.1
    tau: float = 0.0
    noise: str = 'half_normal'
    ambient: float = 35.0


@dataclass(frozen=True)
class GpsCompassRigParams:
    """Simulated GPS receiver and compass of a surface vehicle (node ``gps_compass_driver``).

    Attributes
    ----------
    rate : float
        Hz, sample rate.
    position_sigma : float
        m, standard deviation of each horizontal position axis.
    heading_sigma : float
        rad, standard deviation of the compass heading.
    origin_lat_deg, origin_lon_deg : float
        deg, geodetic position of the map origin.
    """

    rate: float = 5.0
    position_sigma: float = 0.02
    heading_sigma: float = 0.01
    origin_lat_deg: float = 38.7
    origin_lon_deg: float = -9.3


@dataclass(frozen=True)
class ModemRigParams:
    """Simulated Tritech Micron modem (node ``modem_driver``); see :class:`SimModemCore`.

    Attributes
    ----------
    role : str
        ``master`` (follower) or ``slave`` (leader); informative.
    sound_speed : float
        m/s, must match the world's ``acoustic.sound_speed``.
    reply_latency : float
        s, must match ``acoustic.reply_latency``.
    frame_duration : float
        s, must match ``acoustic.frame_duration``.
    bit_rate : float
        bit/s, must match ``acoustic.bit_rate`` (0 = no payload air time).
    range_timeout : float
        s, a request without a reply after this counts as missing.
    """

    role: str = 'master'
    sound_speed: float = 1500.0
    reply_latency: float = 0.5
    frame_duration: float = 0.05
    bit_rate: float = 0.0
    range_timeout: float = 6.0


# ----------------------------------------------------------------------------- samples
@dataclass(frozen=True)
class WindSample:
    """One anemometer reading (fields of plume_msgs/WindReading).

    Attributes
    ----------
    direction : float
        rad, where the flow comes from, robot frame (17.1), (-pi, pi].
    direction_variance : float
        rad^2.
    speed : float
        m/s.
    speed_variance : float
        (m/s)^2.
    """

    direction: float
    direction_variance: float
    speed: float
    speed_variance: float


@dataclass(frozen=True)
class OdourSample:
    """One VOC board reading (fields of plume_msgs/OdourReading).

    Attributes
    ----------
    raw : float
        sensor units, response plus baseline and noise.
    raw_air : float
        sensor units, start-up baseline (running mean while the window is open).
    value : float
        sensor units, ``raw - raw_air`` clipped at 0.
    ready : bool
        False while the baseline window is open.
    """

    raw: float
    raw_air: float
    value: float
    ready: bool


@dataclass(frozen=True)
class RangeBearingSample:
    """One neighbour seen by the IR board (fields of plume_msgs/RangeBearing).

    Attributes
    ----------
    neighbour_id : str
        the neighbour's robot id.
    number : int
        the neighbour's index in the mission (the board's emitter number).
    range : float
        m, measured range.
    bearing : float
        rad, observer frame, CCW+, (-pi, pi].
    elevation : float
        rad, above the observer's x-y plane.
    range_variance : float
        m^2.
    bearing_variance : float
        rad^2.
    """

    neighbour_id: str
    number: int
    range: float
    bearing: float
    elevation: float
    range_variance: float
    bearing_variance: float


@dataclass(frozen=True)
class SalinitySample:
    """One probe reading (fields of plume_msgs/SalinityReading).

    Attributes
    ----------
    salinity : float
        ppt.
    salinity_variance : float
        ppt^2.
    """

    salinity: float
    salinity_variance: float


@dataclass(frozen=True)
class GpsCompassSample:
    """One GPS fix and compass heading.

    Attributes
    ----------
    x, y : float
        m, measured position in the map frame (ENU).
    heading : float
        rad, measured yaw in the map frame (CCW from x), (-pi, pi].
    latitude, longitude : float
        deg, the measured position on the local tangent plane around the origin.
    altitude : float
        m, true z (not measured).
    position_variance : float
        m^2, per axis.
    heading_variance : float
        rad^2.
    """

    x: float
    y: float
    heading: float
    latitude: float
    longitude: float
    altitude: float
    position_variance: float
    heading_variance: float


# ----------------------------------------------------------------------------- rigs
class _Rig:
    """Common part: parameters, generator, ``period`` and parameter-error naming."""

    sensor = ''
    params_type: Type = object

    def __init__(self, params: Any, rng: np.random.Generator) -> None:
        if not isinstance(params, self.params_type):
            raise TypeError(f'{type(self).__name__} takes {self.params_type.__name__}, got '
                            f'{type(params).__name__}')
        self.params = params
        self.rng = rng
        self._check(params.rate > 0.0 and math.isfinite(params.rate), 'rate',
                    f'must be > 0 Hz, got {params.rate}')
        self.period = 1.0 / float(params.rate)

    @property
    def driver(self) -> str:
        """Node name of the driver this rig simulates (prefix of its parameter errors)."""
        return DRIVER_NODE_NAMES[self.sensor]

    def _check(self, condition: bool, field: str, message: str) -> None:
        if not condition:
            raise ValueError(f'{self.driver}.{field}: {message}')

    def _model(self, build, *args: Any, **kwargs: Any) -> Any:
        """Build a sim_models model; its ``field: message`` errors get the driver prefix."""
        try:
            return build(*args, **kwargs)
        except ValueError as exc:
            raise ValueError(f'{self.driver}.{exc}') from None


class WindRig(_Rig):
    """Simulated anemometer: (7.14) axis noise, optional directional noise.

    Parameters
    ----------
    params : WindRigParams
        device parameters.
    rng : np.random.Generator
        the driver's stream.
    """

    sensor = 'wind'
    params_type = WindRigParams

    def __init__(self, params: WindRigParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.model = self._model(WindSensorModel, rng, params.sigma_axis,
                                 params.sigma_direction, params.direction_bias,
                                 params.direction_drift_sigma, params.direction_drift_tau)

    def sample(self, flow_map: Sequence[float], yaw: float, t: float) -> WindSample:
        """Return one reading of the flow ``flow_map`` at a robot heading ``yaw``.

        Parameters
        ----------
        flow_map : sequence of 3 float
            m/s, true flow at the robot in the map frame (direction it blows TO).
        yaw : float
            rad, robot heading in the map frame.
        t : float
            s, sample time (advances the slow direction error, if any).

        Returns
        -------
        WindSample
            direction the measured flow comes from (robot frame), speed and variances.
        """
        direction, speed = self.model.sample(flow_map, yaw, t)         # (7.14)
        return WindSample(direction, self.model.direction_variance(speed), speed,
                          self.model.sigma_axis ** 2)


class OdourRig(_Rig):
    """Simulated VOC board: first-order response/recovery, baseline and noise, then the
    start-up baseline subtraction (5.3.2).

    Parameters
    ----------
    params : OdourRigParams
        device parameters.
    rng : np.random.Generator
        the driver's stream.
    """

    sensor = 'odour'
    params_type = OdourRigParams

    def __init__(self, params: OdourRigParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self._check(params.baseline_window >= 0.0, 'baseline_window',
                    f'must be >= 0 s, got {params.baseline_window}')
        self.model = self._model(OdourSensorModel, rng, dt=self.period, rise_90=params.rise_90,
                                 decay_10=params.decay_10, baseline=params.baseline,
                                 noise=params.noise, gain=params.gain,
                                 exponent=params.exponent, drift_std=params.drift_std,
                                 drift_rate=params.drift_rate, saturation=params.saturation,
                                 quantum=params.quantum)
        self.baseline = BaselineSubtractor(params.baseline_window)
        if params.baseline_before_start and params.baseline_window > 0.0:
            # the trials' three minutes in clean air before each run (5.3.2)
            n = int(round(params.baseline_window * params.rate))
            for k in range(n):
                t = (k - n) * self.period
                self.baseline.update(self.model.update(0.0, t), t)

    def sample(self, concentration: float, t: float) -> OdourSample:
        """Advance the board to ``t`` under the true ``concentration``; return its reading.

        Parameters
        ----------
        concentration : float
            world units, true concentration at the sensor (7.17), held since the last sample.
        t : float
            s, sample time.

        Returns
        -------
        OdourSample
            raw, baseline, subtracted value and baseline readiness.
        """
        raw = self.model.update(concentration, t)                      # (5.3.2) response
        value, raw_air, ready = self.baseline.update(raw, t)           # (5.3.2) baseline
        return OdourSample(raw, raw_air, value, ready)


class RangeBearingRig(_Rig):
    """Simulated IR range-and-bearing board (5.3.3) with per-emitter power bias (17.2.1).

    Parameters
    ----------
    params : RangeBearingRigParams
        device parameters.
    rng : np.random.Generator
        the driver's stream.
    """

    sensor = 'range_bearing'
    params_type = RangeBearingRigParams

    def __init__(self, params: RangeBearingRigParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        ids = [i for i in params.emitter_bias_ids if i]
        factors = list(params.emitter_bias_factors)[:len(ids)] if ids else []
        self._check(len(ids) == len(factors), 'emitter_bias_ids',
                    f'emitter_bias_ids and emitter_bias_factors must have the same length '
                    f'({len(ids)} ids, {len(factors)} factors)')
        for key, factor in zip(ids, factors):
            self._check(factor > 0.0, 'emitter_bias_factors',
                        f'factor of {key} must be > 0, got {factor}')
        self._check(params.max_range >= 0.0, 'max_range',
                    f'must be >= 0 m (0 = unlimited), got {params.max_range}')
        self.emitter_bias = dict(zip(ids, factors))
        self.model = self._model(RangeBearingModel, rng, params.range_rel_sigma,
                                 params.bearing_sigma, self.emitter_bias,
                                 params.elevation_sigma,
                                 params.max_range if params.max_range > 0 else math.inf)

    def sample(self, own_pose: Sequence[float],
               neighbours: Mapping[str, Tuple[int, Sequence[float]]],
               visible: Mapping[str, bool], t: float) -> List[RangeBearingSample]:
        """Return one board cycle: a measurement of every visible neighbour in range.

        Neighbours are measured in sorted id order (that order fixes the noise draws).

        Parameters
        ----------
        own_pose : sequence of 4 float
            ``(x, y, z, yaw)`` of the observer, map frame (m, rad).
        neighbours : mapping of str to (int, pose)
            neighbour id -> (its index in the mission, its ``(x, y, z, yaw)``).
        visible : mapping of str to bool
            the world's line of sight to each neighbour (``World.line_of_sight``); ids
            missing from it are taken as visible.
        t : float
            s, sample time (unused: the board has no dynamics).

        Returns
        -------
        list of RangeBearingSample
            one per detected neighbour.
        """
        out: List[RangeBearingSample] = []
        for name in sorted(neighbours):
            number, pose = neighbours[name]
            result = self.model.measure(own_pose, pose, bool(visible.get(name, True)),
                                        emitter_id=name)                # (5.3.3)
            if result is None:
                continue
            measured_range, bearing, elevation = result
            range_var, bearing_var = self.model.variances(measured_range)
            out.append(RangeBearingSample(name, int(number), measured_range, bearing,
                                          elevation, range_var, bearing_var))
        return out


class SalinityRig(_Rig):
    """Simulated conductivity probe: (25.1) half-normal (or Gaussian) noise, optional lag.

    Parameters
    ----------
    params : SalinityRigParams
        device parameters.
    rng : np.random.Generator
        the driver's stream.
    """

    sensor = 'salinity'
    params_type = SalinityRigParams

    def __init__(self, params: SalinityRigParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.model = self._model(SalinityProbeModel, rng, params.sigma, params.tau,
                                 params.noise, params.ambient)

    def sample(self, salinity: float, t: float) -> SalinitySample:
        """Return one probe reading of the true ``salinity`` (ppt) at time ``t`` (s).

        Parameters
        ----------
        salinity : float
            ppt, true salinity at the probe.
        t : float
            s, sample time.

        Returns
        -------
        SalinitySample
            measured salinity and its variance.
        """
        value, variance = self.model.sample(salinity, t)               # (25.1)
        return SalinitySample(value, variance)


class GpsCompassRig(_Rig):
    """Simulated GPS receiver and compass (24.1).

    Parameters
    ----------
    params : GpsCompassRigParams
        device parameters.
    rng : np.random.Generator
        the driver's stream.
    """

    sensor = 'gps_compass'
    params_type = GpsCompassRigParams

    def __init__(self, params: GpsCompassRigParams, rng: np.random.Generator) -> None:
        super().__init__(params, rng)
        self.model = self._model(GpsCompassModel, rng, params.position_sigma,
                                 params.heading_sigma, params.origin_lat_deg,
                                 params.origin_lon_deg)

    def sample(self, pose: Sequence[float], t: float) -> GpsCompassSample:
        """Return one fix and heading of the true ``pose`` ``(x, y, z, yaw)`` (m, rad).

        Parameters
        ----------
        pose : sequence of 4 float
            true pose in the map frame.
        t : float
            s, sample time (unused).

        Returns
        -------
        GpsCompassSample
            measured position (map and geodetic), heading and variances.
        """
        x, y, heading, lat, lon = self.model.sample(pose)
        return GpsCompassSample(x, y, heading, lat, lon, float(pose[2]),
                                self.model.position_sigma ** 2, self.model.heading_sigma ** 2)


#: sensor -> (parameters dataclass, rig class)
RIG_TYPES: Dict[str, Tuple[type, type]] = {
    'wind': (WindRigParams, WindRig),
    'odour': (OdourRigParams, OdourRig),
    'range_bearing': (RangeBearingRigParams, RangeBearingRig),
    'salinity': (SalinityRigParams, SalinityRig),
    'gps_compass': (GpsCompassRigParams, GpsCompassRig),
}

#: sensor -> node name of its driver (also the label of its noise stream); ``modem`` has no
#: entry in RIG_TYPES (its rig is SimModemCore, see :func:`make_modem`)
DRIVER_NODE_NAMES: Dict[str, str] = {
    'wind': 'wind_driver',
    'odour': 'odour_driver',
    'range_bearing': 'range_bearing_driver',
    'salinity': 'salinity_driver',
    'gps_compass': 'gps_compass_driver',
    'modem': 'modem_driver',
}

#: sensor -> parameters dataclass, the modem included
PARAMS_TYPES: Dict[str, type] = {**{s: p for s, (p, _) in RIG_TYPES.items()},
                                 'modem': ModemRigParams}


# ----------------------------------------------------------------------------- construction
def _did_you_mean(name: str, known: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=1)
    return f' (did you mean {close[0]!r}?)' if close else ''


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_))


def _coerce(where: str, default: Any, value: Any) -> Any:
    """Return ``value`` converted to the type of ``default``; ValueError naming ``where``."""
    if isinstance(default, bool):
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        raise ValueError(f'{where}: expected a bool, got {value!r}')
    if isinstance(default, int):
        if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
            return int(value)
        raise ValueError(f'{where}: expected an integer, got {value!r}')
    if isinstance(default, float):
        if _is_number(value):
            return float(value)
        raise ValueError(f'{where}: expected a number, got {value!r}')
    if isinstance(default, str):
        if isinstance(value, str):
            return value
        raise ValueError(f'{where}: expected a string, got {value!r}')
    if isinstance(default, tuple):
        if isinstance(value, (str, bytes)) or not isinstance(
                value, (list, tuple, array.array, np.ndarray)):
            raise ValueError(f'{where}: expected a list, got {value!r}')
        element = default[0] if default else ''
        return tuple(_coerce(f'{where}[{i}]', element, v) for i, v in enumerate(value))
    raise TypeError(f'{where}: unsupported parameter type {type(default).__name__}')


def params_from_values(sensor: str, values: Union[Mapping[str, Any], Any]) -> Any:
    """Return the parameters dataclass of ``sensor`` from parameter ``values``.

    Parameters
    ----------
    sensor : str
        a key of :data:`PARAMS_TYPES` (``wind``, ``odour``, ``range_bearing``, ``salinity``,
        ``gps_compass``, ``modem``).
    values : mapping or parameters dataclass
        parameter name -> value, as the driver node's parameter file gives them; missing
        names take the node's defaults; :data:`NODE_ONLY_PARAMETERS` are ignored. Numbers are
        accepted for float fields, lists (or tuples, arrays) for list fields. A parameters
        instance of the right type is returned as is.

    Returns
    -------
    parameters dataclass
        e.g. :class:`WindRigParams`.

    Raises
    ------
    ValueError
        for an unknown sensor, an unknown parameter (with a close match if there is one) or a
        value of the wrong type, naming ``<driver>.<parameter>``.
    """
    if sensor not in PARAMS_TYPES:
        raise ValueError(f'unknown sensor {sensor!r}{_did_you_mean(sensor, PARAMS_TYPES)}; '
                         f'known: {sorted(PARAMS_TYPES)}')
    params_type = PARAMS_TYPES[sensor]
    if isinstance(values, params_type):
        return values
    if not isinstance(values, Mapping):
        raise ValueError(f'{DRIVER_NODE_NAMES[sensor]}: parameters must be a mapping, got '
                         f'{type(values).__name__}')
    driver = DRIVER_NODE_NAMES[sensor]
    defaults = {f.name: f.default for f in dataclasses.fields(params_type)}
    kwargs = {}
    for key, value in values.items():
        if key in NODE_ONLY_PARAMETERS:
            continue
        if key not in defaults:
            raise ValueError(f'{driver}.{key}: unknown parameter'
                             f'{_did_you_mean(str(key), defaults)}; known: {sorted(defaults)}')
        kwargs[key] = _coerce(f'{driver}.{key}', defaults[key], value)
    return params_type(**kwargs)


def make_rig(sensor: str, values: Union[Mapping[str, Any], Any],
             rng: np.random.Generator) -> Any:
    """Build the rig of ``sensor`` from parameter values, drawing from ``rng``.

    Parameters
    ----------
    sensor : str
        a key of :data:`RIG_TYPES`.
    values : mapping or parameters dataclass
        see :func:`params_from_values`.
    rng : np.random.Generator
        the driver's stream: ``driver_generator(seed, robot_id, DRIVER_NODE_NAMES[sensor])``
        reproduces the ROS graph's samples.

    Returns
    -------
    WindRig, OdourRig, RangeBearingRig, SalinityRig or GpsCompassRig

    Raises
    ------
    ValueError
        naming ``<driver>.<parameter>`` for an unknown, mistyped or out-of-range parameter.
    """
    if sensor not in RIG_TYPES:
        hint = ' (the modem rig is built by make_modem)' if sensor == 'modem' else \
            _did_you_mean(sensor, RIG_TYPES)
        raise ValueError(f'unknown sensor rig {sensor!r}{hint}; known: {sorted(RIG_TYPES)}')
    _, rig_type = RIG_TYPES[sensor]
    return rig_type(params_from_values(sensor, values), rng)


def make_modem(own_id: str, values: Union[Mapping[str, Any], ModemRigParams, None] = None
               ) -> SimModemCore:
    """Build the simulated modem of vehicle ``own_id`` from ``modem_driver`` parameter values.

    Parameters
    ----------
    own_id : str
        the vehicle's name (its modem name in the world).
    values : mapping or ModemRigParams, optional
        see :func:`params_from_values`; None = the defaults.

    Returns
    -------
    SimModemCore

    Raises
    ------
    ValueError
        naming ``modem_driver.<parameter>``.
    """
    params: ModemRigParams = params_from_values('modem', {} if values is None else values)
    if params.role not in ('master', 'slave'):
        raise ValueError(f"modem_driver.role: must be 'master' or 'slave', got "
                         f'{params.role!r}')
    try:
        return SimModemCore(own_id, params.sound_speed, params.reply_latency,
                            params.frame_duration, params.bit_rate, params.range_timeout)
    except ValueError as exc:
        raise ValueError(f'modem_driver.{exc}') from None


def ros_default(value: Any) -> Any:
    """Return a parameters-dataclass default as a ROS parameter value (tuples become lists)."""
    return list(value) if isinstance(value, tuple) else value


def parameter_defaults(sensor: str) -> Dict[str, Any]:
    """Return ``{name: default}`` of ``sensor``'s parameters (ROS form: lists, not tuples)."""
    return {f.name: ros_default(f.default) for f in dataclasses.fields(PARAMS_TYPES[sensor])}


__all__ = ['DRIVER_NODE_NAMES', 'GpsCompassRig', 'GpsCompassRigParams', 'GpsCompassSample',
           'ModemRigParams', 'NODE_ONLY_PARAMETERS', 'OdourRig', 'OdourRigParams',
           'OdourSample', 'PARAMS_TYPES', 'RIG_TYPES', 'RangeBearingRig',
           'RangeBearingRigParams', 'RangeBearingSample', 'SalinityRig', 'SalinityRigParams',
           'SalinitySample', 'WindRig', 'WindRigParams', 'WindSample', 'make_modem', 'make_rig',
           'parameter_defaults', 'params_from_values', 'ros_default']
