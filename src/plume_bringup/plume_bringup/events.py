"""Mission events: the ``events:`` schema of a mission file and its schedule (ROS-free).

The parser, the :class:`Event` record, the :class:`EventSchedule` and the world actions live in
:mod:`plume_sim.core.events` (the world node reads the same file and must not import this
package); this module adds the controller action ``set_mode`` and checks a whole list against
the mission's robots. Both runners take the list from :func:`validate_events`:

* the world (the world node, or the headless runner's ``World``) applies the world actions at
  their time with :func:`plume_sim.core.events.apply_world_event`;
* the controller side is the runner's: ``set_mode`` calls ``TracerCore.set_mode`` (the
  ``tracer/set_mode`` service in the graph) of the named tracer, or of every tracer not
  silenced; ``silence`` stops the robot's own sensing, control and sharing (in the graph the
  launcher stops the robot's nodes) and drops it from the end rule
  (:meth:`plume_bringup.end_rule.EndRule.drop`).

Schema (``t`` in s of sim time, >= 0; exactly one action per entry)::

    events:
      - {t: 30.0, set_mode: windless}              # every tracer; or add robot: k2
      - {t: 60.0, silence: k5}
      - {t: 20.0, radio_loss_probability: 0.3}
      - {t: 20.0, acoustic_loss_probability: 0.2}
      - {t: 20.0, acoustic_outlier_probability: 1.0}
      - {t: 40.0, outage: acoustic, until: 55.0}   # or outage: radio
      - {t: 90.0, flow_direction: 0.5, flow_speed: 1.0}   # rad (flow comes FROM), m/s

``set_mode`` takes ``finding``, ``tracing``, ``windless``, ``stopped`` or ``parked``
(``source_declared`` is the tracer's result, not a request).
"""

from __future__ import annotations

from typing import Any, Dict, Iterable, List, Mapping, Optional

from formation_control.core import MODE_BY_NAME
from plume_sim.core.events import (ActionSpec, Event, EventError, WORLD_ACTIONS,
                                   apply_world_event, check_world_events, flow_velocity,
                                   parse_events, robot_name, world_events)
from plume_sim.core.events import EventSchedule as _WorldEventSchedule

#: modes a ``set_mode`` event may request (TracerStatus.MODE_* by name)
SETTABLE_MODES = ('finding', 'tracing', 'windless', 'stopped', 'parked')
#: roles that run the tracer (and offer ``tracer/set_mode``)
TRACER_ROLES = ('tracer', 'marine_leader')
#: actions the controllers apply (the rest are world actions, plus ``silence`` which is both)
CONTROLLER_ACTIONS = ('set_mode', 'silence')

__all__ = ['ACTIONS', 'CONTROLLER_ACTIONS', 'Event', 'EventError', 'EventSchedule',
           'SETTABLE_MODES', 'WORLD_ACTIONS', 'apply_event', 'apply_world_event',
           'check_world_events', 'controller_events', 'flow_velocity', 'mode_value',
           'set_mode_targets', 'validate_events', 'world_events']


def _check_set_mode(values: Dict[str, Any], t: float, where: str) -> Dict[str, Any]:
    mode = values['set_mode']
    if mode not in SETTABLE_MODES:
        raise EventError(f'{where}.set_mode: expected one of {", ".join(SETTABLE_MODES)}, '
                         f'got {mode!r}')
    robot = values.get('robot')
    return {'set_mode': mode,
            'robot': None if robot is None else robot_name(f'{where}.robot', robot)}


#: every action of a mission event
ACTIONS: Dict[str, ActionSpec] = {
    'set_mode': ActionSpec(frozenset({'set_mode'}), frozenset({'set_mode'}),
                           frozenset({'robot'}), _check_set_mode),
    **WORLD_ACTIONS,
}


def mode_value(name: str) -> int:
    """Return the TracerStatus.MODE_* value of a settable mode name."""
    if name not in SETTABLE_MODES:
        raise ValueError(f'set_mode: expected one of {", ".join(SETTABLE_MODES)}, got {name!r}')
    return MODE_BY_NAME[name]


def validate_events(raw: Any, roles: Optional[Mapping[str, str]] = None) -> List[Event]:
    """Validate a mission's ``events:`` list and return its events in file order.

    Parameters
    ----------
    raw : list or None
        the ``mission.events`` value.
    roles : mapping, optional
        robot name -> role (``mission.robots``); with it, robot names are checked: a silenced
        robot must exist, a ``set_mode`` robot must be a tracer (``tracer`` or
        ``marine_leader``), ``set_mode`` without a robot needs at least one tracer, and a
        marine leader cannot be set ``windless`` (the tracer rejects it).

    Raises
    ------
    EventError
        (a ``ValueError``) whose message starts with the field, ``mission.events[i].<field>``.
    """
    events = parse_events(raw, ACTIONS)
    if roles is None:
        return events
    tracers = [n for n, role in roles.items() if role in TRACER_ROLES]
    for event in events:
        where, p = event.where, event.params
        if event.action == 'silence' and p['silence'] not in roles:
            raise EventError(f'{where}.silence: no robot {p["silence"]!r} in mission.robots '
                             f'(have: {", ".join(roles)})')
        if event.action != 'set_mode':
            continue
        if p['robot'] is None and not tracers:
            raise EventError(f'{where}.set_mode: the mission has no tracer to switch')
        if p['robot'] is not None and roles.get(p['robot']) not in TRACER_ROLES:
            raise EventError(f'{where}.robot: {p["robot"]!r} is not a tracer of the mission '
                             f'(tracers: {", ".join(tracers) or "none"})')
        targets = [p['robot']] if p['robot'] else tracers
        if p['set_mode'] == 'windless' and any(roles[n] == 'marine_leader' for n in targets):
            raise EventError(f'{where}.set_mode: windless tracing is not defined for the '
                             'marine leader')
    return events


def controller_events(events: List[Event]) -> List[Event]:
    """Return the events the controller side applies (``set_mode`` and ``silence``)."""
    return [e for e in events if e.action in CONTROLLER_ACTIONS]


def set_mode_targets(event: Event, tracers: List[str], silenced=()) -> List[str]:
    """Return the tracers a ``set_mode`` event switches: its robot, or every one not silenced."""
    robot = event.params['robot']
    if robot is not None:
        return [] if robot in silenced else [robot]
    return [n for n in tracers if n not in silenced]


class EventSchedule(_WorldEventSchedule):
    """:class:`plume_sim.core.events.EventSchedule` that also takes a raw ``events:`` list.

    Parameters
    ----------
    events : iterable
        validated :class:`Event` objects, or the mission's raw entries (validated here with
        :func:`validate_events`, without the robot-name checks).
    """

    def __init__(self, events: Iterable = ()) -> None:
        items = list(events or ())
        if items and not all(isinstance(e, Event) for e in items):
            items = validate_events(items)
        super().__init__(items)


def apply_event(event: Event, run, t: Optional[float] = None) -> str:
    """Apply one event, both sides, to a headless run; return a one-line description.

    Parameters
    ----------
    event : Event
        a validated event.
    run : object
        the headless mission: ``run.world`` (a ``plume_sim`` World), ``run.end_rule`` (an
        :class:`~plume_bringup.end_rule.EndRule`) and ``run.stacks``, one object per robot with
        ``name``, ``spec.role``, a settable ``silent`` flag and ``controller`` (a tracer's has
        ``set_mode(mode: int) -> (accepted, message)``, as ``TracerCore``).
    t : float, optional
        s, the sim time it is applied at (for the message only).

    A ``set_mode`` a tracer rejects (e.g. ``finding`` without a finding formation) is
    reported in the returned line and the run goes on, as the graph's ``tracer/set_mode``
    service answers the launcher.

    Raises
    ------
    ValueError
        naming ``mission.events[i]`` when a robot is unknown.
    """
    stacks = {s.name: s for s in run.stacks}
    text = ''
    if event.action in WORLD_ACTIONS:
        text = apply_world_event(run.world, event)
    if event.action == 'silence':
        name = event.params['silence']
        if name not in stacks:
            raise ValueError(f'{event.where}.silence: no robot {name!r} in the run')
        stacks[name].silent = True
        run.end_rule.drop(name)
    elif event.action == 'set_mode':
        tracers = [s.name for s in run.stacks if s.spec.role in TRACER_ROLES]
        silenced = [s.name for s in run.stacks if s.silent]
        mode = mode_value(event.params['set_mode'])
        targets = set_mode_targets(event, tracers, silenced)
        rejected = []
        for name in targets:
            accepted, message = stacks[name].controller.set_mode(mode)
            if not accepted:        # as the tracer node's service answers: logged, run goes on
                rejected.append(f'{name} rejected it ({message})')
        text = f'{", ".join(targets) or "no tracer"} set to {event.params["set_mode"]}'
        if rejected:
            text += '; ' + '; '.join(rejected)
    return text if t is None else f'{t:.2f} s: {text}'
