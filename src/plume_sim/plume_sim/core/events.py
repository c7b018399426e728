"""Timed mission events: schema, schedule and the world-side application (ROS-free).

A mission's ``events:`` list scripts changes at given sim times. Each entry has ``t`` (s of
sim time, >= 0) and exactly one action::

    events:
      - {t: 30.0, set_mode: windless}               # every tracer (or robot: k2): finding,
                                                   #   tracing, windless, stopped, parked
      - {t: 60.0, silence: k5}                      # k5 stops sensing, commanding, sharing
      - {t: 20.0, radio_loss_probability: 0.3}      # per transmission and receiver
      - {t: 20.0, acoustic_loss_probability: 0.2}   # per reception
      - {t: 20.0, acoustic_outlier_probability: 1}  # multipath bursts (0 - 1)
      - {t: 20.0, acoustic_burst_loss_probability: 0.2, burst_mean_duration: 10.0}
                                                   # bursty loss (Gilbert-Elliott), [0, 1)
      - {t: 40.0, outage: acoustic, until: 55.0}    # nothing gets through in [t, until)
      - {t: 90.0, flow_direction: 0.5, flow_speed: 1.0}   # scripted mean flow

``flow_direction`` is the direction the flow comes **from** in the map frame (rad,
counter-clockwise from +x), the convention of the wind sensors (17.1) and of the tracer's
current direction (24.1): ``0`` is a flow from +x towards -x, the tunnel's 1 m/s laminar wind
(7.14). The mean velocity becomes ``-flow_speed (cos d, sin d)``; its vertical part is kept.

This module is the lower half: the :class:`Event` record, the one parser (:func:`parse_event`,
errors name ``mission.events[i].<field>``), the world actions (:data:`WORLD_ACTIONS`), the
:class:`EventSchedule` and :func:`apply_world_event`. ``plume_bringup.events`` adds the
controller action ``set_mode`` to the same parser and validates whole mission lists; the world
node reads only the world actions of a mission with :func:`world_events`.

Timing: an event with time ``t_e`` takes effect at the first world step that starts at or after
``t_e`` (``EventSchedule.due(world.t)`` before ``World.step()``). Outage windows are in sim
time from the event's own ``t`` to ``until``, whatever the step.

What the world actions change:

* ``silence``: :meth:`plume_sim.core.world.World.silence` -- the vehicle is stopped and its
  commands are ignored from then on, its modem neither transmits nor receives (nor answers as
  a transponder), radio links from and to it fail, and its IR board is off
  (``World.line_of_sight`` is False with it at either end); its body stays in the arena and
  still occludes the other robots' IR paths. The controller side (the robot's own nodes or
  cores stop) is the runner's part.
* ``radio_loss_probability`` / ``acoustic_loss_probability`` /
  ``acoustic_outlier_probability``: the channel's probability from then on (the random streams
  are consumed as before, so the rest of the run is otherwise unchanged).
* ``acoustic_burst_loss_probability`` (optional ``burst_mean_duration``, s, > 0; default: the
  medium's): the bursty loss of :class:`plume_sim.core.channels.BurstLoss` from then on, the
  long-run fraction of time a path is bad; a new value restarts the paths' chains (from the
  bursts' own stream; the other streams are unchanged).
* ``outage``: every radio transmission (at its send time) or acoustic reception (at its
  arrival time) inside the window is lost.
* ``flow_direction`` + ``flow_speed``: the mean flow of a uniform or meandering flow. The
  filament plume is advected by the new flow from then on; a freshwater salinity field keeps
  the shape it was built with; a gridded (CFD) flow cannot be scripted (rejected before the
  run starts by :func:`check_world_events`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

LINKS = ('radio', 'acoustic')


class EventError(ValueError):
    """A mission event is malformed; the message starts with ``mission.events[i]...``."""


@dataclasses.dataclass(frozen=True)
class Event:
    """One validated mission event.

    Attributes
    ----------
    t : float
        s, sim time at which the event takes effect.
    action : str
        ``set_mode``, ``silence``, ``radio_loss_probability``, ``acoustic_loss_probability``,
        ``acoustic_outlier_probability``, ``acoustic_burst_loss_probability``, ``outage`` or
        ``flow``.
    params : dict
        the entry's other fields, validated (same names as in the mission file, e.g.
        ``{'outage': 'acoustic', 'until': 55.0}`` or ``{'set_mode': 'windless',
        'robot': None}``).
    index : int
        position in ``mission.events`` (ties in ``t`` keep this order).
    """

    t: float
    action: str
    params: Dict[str, Any]
    index: int = 0

    @property
    def where(self) -> str:
        """Return ``mission.events[i]`` (for messages)."""
        return f'mission.events[{self.index}]'


@dataclasses.dataclass(frozen=True)
class ActionSpec:
    """How one action is written: the keys that select it, required and optional fields.

    ``check(values, t, where)`` validates the fields (a dict of the entry without ``t``) and
    returns them normalised, raising :class:`EventError` naming ``where.<field>``.
    """

    triggers: frozenset
    required: frozenset
    optional: frozenset
    check: Callable[[Dict[str, Any], float, str], Dict[str, Any]]


def _number(where: str, value: Any, low: Optional[float] = None,
            high: Optional[float] = None, above: Optional[float] = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(float(value)):
        raise EventError(f'{where}: expected a finite number, got {value!r}')
    value = float(value)
    if low is not None and value < low:
        raise EventError(f'{where}: must be >= {low:g}, got {value:g}')
    if high is not None and value > high:
        raise EventError(f'{where}: must be <= {high:g}, got {value:g}')
    if above is not None and not value > above:
        raise EventError(f'{where}: must be > {above:g}, got {value:g}')
    return value


def robot_name(where: str, value: Any) -> str:
    """Return ``value`` if it is a robot name (non-empty string), else raise EventError."""
    if not isinstance(value, str) or not value:
        raise EventError(f'{where}: expected a robot name, got {value!r}')
    return value


def _check_silence(values: Dict[str, Any], t: float, where: str) -> Dict[str, Any]:
    return {'silence': robot_name(f'{where}.silence', values['silence'])}


def _probability(key: str) -> Callable[[Dict[str, Any], float, str], Dict[str, Any]]:
    def check(values: Dict[str, Any], t: float, where: str) -> Dict[str, Any]:
        return {key: _number(f'{where}.{key}', values[key], 0.0, 1.0)}
    return check


def _check_burst_loss(values: Dict[str, Any], t: float, where: str) -> Dict[str, Any]:
    key = 'acoustic_burst_loss_probability'
    value = _number(f'{where}.{key}', values[key], 0.0)
    if not value < 1.0:
        raise EventError(f'{where}.{key}: must be < 1 (a path that is always bad), got '
                         f'{value:g}')
    out = {key: value}
    if 'burst_mean_duration' in values:
        out['burst_mean_duration'] = _number(f'{where}.burst_mean_duration',
                                             values['burst_mean_duration'], above=0.0)
    return out


def _check_outage(values: Dict[str, Any], t: float, where: str) -> Dict[str, Any]:
    link = values['outage']
    if link not in LINKS:
        raise EventError(f'{where}.outage: expected a link, one of {", ".join(LINKS)}; '
                         f'got {link!r}')
    return {'outage': link, 'until': _number(f'{where}.until', values['until'], above=t)}


def _check_flow(values: Dict[str, Any], t: float, where: str) -> Dict[str, Any]:
    return {'flow_direction': _number(f'{where}.flow_direction', values['flow_direction']),
            'flow_speed': _number(f'{where}.flow_speed', values['flow_speed'], 0.0)}


def _spec(triggers: Iterable[str], required: Iterable[str] = (), optional: Iterable[str] = (),
          check=None) -> ActionSpec:
    triggers = frozenset(triggers)
    return ActionSpec(triggers, triggers | frozenset(required), frozenset(optional), check)


#: actions the world applies (:func:`apply_world_event`)
WORLD_ACTIONS: Dict[str, ActionSpec] = {
    'silence': _spec(['silence'], check=_check_silence),
    'radio_loss_probability': _spec(['radio_loss_probability'],
                                    check=_probability('radio_loss_probability')),
    'acoustic_loss_probability': _spec(['acoustic_loss_probability'],
                                       check=_probability('acoustic_loss_probability')),
    'acoustic_outlier_probability': _spec(['acoustic_outlier_probability'],
                                          check=_probability('acoustic_outlier_probability')),
    'acoustic_burst_loss_probability': _spec(['acoustic_burst_loss_probability'],
                                             optional=['burst_mean_duration'],
                                             check=_check_burst_loss),
    'outage': _spec(['outage'], ['until'], check=_check_outage),
    'flow': _spec(['flow_direction', 'flow_speed'], check=_check_flow),
}


def action_of(raw: Mapping, index: int, actions: Mapping[str, ActionSpec]) -> Optional[str]:
    """Return the action an entry selects among ``actions`` (None if it selects none).

    Raises
    ------
    EventError
        when the entry is not a mapping or selects more than one action.
    """
    where = f'mission.events[{index}]'
    if not isinstance(raw, Mapping):
        raise EventError(f'{where}: expected a mapping {{t: s, <action>: ...}}, got {raw!r}')
    keys = set(raw) - {'t'}
    found = [name for name, spec in actions.items() if spec.triggers & keys]
    if len(found) > 1:
        raise EventError(f'{where}: more than one action ({", ".join(found)}); give each '
                         'its own event')
    return found[0] if found else None


def parse_event(raw: Mapping, index: int, actions: Mapping[str, ActionSpec]) -> Event:
    """Validate one ``mission.events[index]`` entry against ``actions``; return the Event.

    Raises
    ------
    EventError
        naming ``mission.events[index].<field>``: missing or negative ``t``, no action or more
        than one, a missing or unknown field, a value out of range.
    """
    where = f'mission.events[{index}]'
    action = action_of(raw, index, actions)
    if action is None:
        raise EventError(f'{where}: no action; expected one of {", ".join(sorted(actions))} '
                         '(see the mission schema)')
    if 't' not in raw:
        raise EventError(f'{where}.t: required field is missing (s of sim time)')
    t = _number(f'{where}.t', raw['t'], 0.0)
    spec = actions[action]
    values = {k: v for k, v in raw.items() if k != 't'}
    for key in sorted(values):
        if key not in spec.required | spec.optional:
            allowed = ', '.join(sorted({'t'} | spec.required | spec.optional))
            raise EventError(f'{where}.{key}: not a field of a {action} event; allowed: '
                             f'{allowed}')
    for key in sorted(spec.required):
        if key not in values:
            raise EventError(f'{where}.{key}: required field of a {action} event is missing')
    return Event(t=t, action=action, params=spec.check(values, t, where), index=index)


def parse_events(raw: Any, actions: Mapping[str, ActionSpec]) -> List[Event]:
    """Validate a whole ``mission.events`` list (None = no events) against ``actions``."""
    if raw is None:
        return []
    if not isinstance(raw, (list, tuple)):
        raise EventError(f'mission.events: expected a list of events, got {raw!r}')
    return [parse_event(entry, i, actions) for i, entry in enumerate(raw)]


def world_events(raw: Any, world=None) -> List[Event]:
    """Return the world events of a raw ``mission.events`` list, validated.

    Entries whose action is not a world action (``set_mode``, which the controllers apply)
    are skipped here; the mission loader validates them. With ``world`` the events are also
    checked against it (:func:`check_world_events`).
    """
    if raw is None:
        return []
    if not isinstance(raw, (list, tuple)):
        raise EventError(f'mission.events: expected a list of events, got {raw!r}')
    events = [parse_event(entry, i, WORLD_ACTIONS) for i, entry in enumerate(raw)
              if action_of(entry, i, WORLD_ACTIONS) is not None]
    if world is not None:
        check_world_events(world, events)
    return events


def flow_velocity(direction: float, speed: float, vertical: float = 0.0) -> np.ndarray:
    """Return the mean velocity (3,) m/s of a flow coming from ``direction`` (rad, map).

    The velocity points where the flow blows to: ``-speed (cos d, sin d)``.
    """
    return np.array([-speed * math.cos(direction), -speed * math.sin(direction),
                     float(vertical)])


def check_world_events(world, events: Sequence[Event]) -> None:
    """Raise :class:`EventError` if a world event cannot apply to ``world``.

    A silenced robot must exist; a flow event needs a flow model with a settable mean
    (uniform or meandering); a meandering flow needs a non-zero horizontal speed.
    """
    for event in events:
        if event.action == 'silence' and event.params['silence'] not in world.vehicles:
            raise EventError(f'{event.where}.silence: no robot {event.params["silence"]!r} '
                             f'in the world (robots: {", ".join(world.robot_names)})')
        if event.action == 'flow':
            model = world.flow_model
            if not hasattr(model, 'set_mean_velocity'):
                raise EventError(f'{event.where}: the world\'s {type(model).__name__} cannot '
                                 'be scripted (uniform and meandering flows can)')
            try:
                model.check_mean_velocity(flow_velocity(event.params['flow_direction'],
                                                        event.params['flow_speed']))
            except ValueError as error:
                raise EventError(f'{event.where}.flow_speed: {error}') from None


def apply_world_event(world, event: Event) -> str:
    """Apply one world event to ``world`` (a :class:`plume_sim.core.world.World`).

    Returns
    -------
    str
        a one-line description for logs.

    Raises
    ------
    ValueError
        if ``event`` is not a world action.
    """
    p = event.params
    if event.action == 'silence':
        world.silence(p['silence'])
        return f'{p["silence"]} silenced'
    if event.action == 'radio_loss_probability':
        world.radio.set_loss_probability(p['radio_loss_probability'])
        return f'radio loss probability {p["radio_loss_probability"]:g}'
    if event.action == 'acoustic_loss_probability':
        world.acoustic.set_loss_probability(p['acoustic_loss_probability'])
        return f'acoustic loss probability {p["acoustic_loss_probability"]:g}'
    if event.action == 'acoustic_outlier_probability':
        world.acoustic.set_outlier_probability(p['acoustic_outlier_probability'])
        return f'acoustic outlier probability {p["acoustic_outlier_probability"]:g}'
    if event.action == 'acoustic_burst_loss_probability':
        world.acoustic.set_burst_loss(p['acoustic_burst_loss_probability'],
                                      p.get('burst_mean_duration'))
        return (f'acoustic burst loss {p["acoustic_burst_loss_probability"]:g} '
                f'(mean burst {world.acoustic.bursts.mean_bad:g} s)')
    if event.action == 'outage':
        link = world.radio if p['outage'] == 'radio' else world.acoustic
        link.add_outage(event.t, p['until'])
        return f'{p["outage"]} outage {event.t:g}-{p["until"]:g} s'
    if event.action == 'flow':
        vertical = float(world.mean_flow[2])
        world.set_mean_flow(flow_velocity(p['flow_direction'], p['flow_speed'], vertical))
        return (f'flow from {p["flow_direction"]:g} rad at {p["flow_speed"]:g} m/s')
    raise ValueError(f'{event.where}: {event.action} is not a world event')


class EventSchedule:
    """Events in time order; :meth:`due` hands out each one once, when its time is reached.

    Parameters
    ----------
    events : iterable of Event
        validated events, in any order (equal times keep their mission order).
    """

    #: s, tolerance on "reached" (world time is a multiple of the step, in floating point)
    EPSILON = 1e-9

    def __init__(self, events: Iterable[Event] = ()) -> None:
        self._pending: List[Event] = sorted(events, key=lambda e: (e.t, e.index))
        self.applied: List[Tuple[float, Event]] = []

    def due(self, t: float) -> List[Event]:
        """Return (and remove) the events with ``event.t <= t``, in order."""
        out = []
        while self._pending and self._pending[0].t <= t + self.EPSILON:
            event = self._pending.pop(0)
            self.applied.append((float(t), event))
            out.append(event)
        return out

    @property
    def pending(self) -> List[Event]:
        """Events not handed out yet, in order."""
        return list(self._pending)

    @property
    def next_time(self) -> float:
        """s, time of the next pending event (``inf`` when none is left)."""
        return self._pending[0].t if self._pending else math.inf

    def __len__(self) -> int:
        return len(self._pending)
