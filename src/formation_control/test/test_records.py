"""The typed share and status records, their message conversions and the mode machine."""

import dataclasses
import math

import pytest

from formation_control.config import load_formation
from formation_control.core import (MODE_FINDING, MODE_PARKED, MODE_SOURCE_DECLARED,
                                    MODE_STOPPED, MODE_TRACING, MODE_WINDLESS, ModeMachine,
                                    NeighbourMeasurement, Share, Status, TracerCore,
                                    TracerParams)
from formation_control.core.baselines import BaselineCore
from formation_control.core.modes import SourceDeclaration

plume_msgs = pytest.importorskip('plume_msgs.msg')


def _message_fields(msg_type):
    return [name for name in msg_type.get_fields_and_field_types() if name != 'header']


def test_records_have_exactly_the_message_fields_in_order():
    assert [f.name for f in dataclasses.fields(Share)] == \
        _message_fields(plume_msgs.FormationShare)
    assert [f.name for f in dataclasses.fields(Status)] == \
        _message_fields(plume_msgs.TracerStatus)


def test_share_round_trips_through_formation_share():
    from formation_control.messages import share_from_msg, share_to_msg
    share = Share(robot_id='k2', max_filtered_odour=12.5, neighbour_ids=('k1', 'k3'),
                  neighbour_ranges=(0.4, 0.55), has_position=True, position=(1.0, -2.0, 0.0),
                  heading=0.3, crosswind_scale=1.2, relayed_odour=7.0)
    msg = share_to_msg(share, plume_msgs.FormationShare().header.stamp)
    assert msg.header.frame_id == 'map'
    assert share_from_msg(msg) == share
    assert share_to_msg(Share(robot_id='k1'), msg.header.stamp).header.frame_id == 'k1/base_link'


def test_status_to_msg_copies_every_field():
    from formation_control.messages import status_to_msg
    values = {f.name: 0.5 + i for i, f in enumerate(dataclasses.fields(Status))
              if f.type in ('float', float)}
    status = Status(robot_id='k3', mode=MODE_WINDLESS, active_neighbours=('k2',),
                    source_declared=True, **values)
    msg = status_to_msg(status, plume_msgs.TracerStatus().header.stamp, 'k3/base_link')
    assert msg.header.frame_id == 'k3/base_link'
    assert (msg.robot_id, msg.mode, list(msg.active_neighbours), msg.source_declared) == \
        ('k3', MODE_WINDLESS, ['k2'], True)
    assert {name: getattr(msg, name) for name in values} == values


def test_tracer_output_carries_frozen_typed_records():
    core = TracerCore(TracerParams(park_until_odour=False), 'k2', load_formation('line3'))
    core.add_range(NeighbourMeasurement('k1', 0.5, 1.5, 0.0, 0.0))
    core.add_odour(30.0, 0.0)
    out = core.step(0.0)
    assert isinstance(out.share, Share) and isinstance(out.status, Status)
    assert (out.share.neighbour_ids, out.share.neighbour_ranges) == (('k1',), (0.5,))
    assert out.share.max_filtered_odour == out.status.max_filtered_odour == 30.0
    assert out.status.active_neighbours == ('k1',) and out.status.mode == MODE_TRACING
    with pytest.raises(dataclasses.FrozenInstanceError):
        out.share.max_filtered_odour = 0.0


def test_add_share_takes_a_mapping_like_the_record_and_rejects_unknown_fields():
    formation = load_formation('line3')
    typed, mapped = (TracerCore(TracerParams(), 'k2', formation) for _ in range(2))
    typed.add_share(Share(robot_id='k1', max_filtered_odour=4.0), 0.0)
    mapped.add_share({'robot_id': 'k1', 'max_filtered_odour': 4.0}, 0.0)
    assert typed.odour_values(0.1) == mapped.odour_values(0.1) == {'k1': 4.0}
    with pytest.raises(ValueError, match='odor'):
        mapped.add_share({'robot_id': 'k3', 'odor': 1.0}, 0.0)


def test_baseline_status_is_the_same_record_with_formation_fields_nan():
    out = BaselineCore('upwind', robot_id='k1').step(0.0)
    assert isinstance(out.status, Status) and out.status.robot_id == 'k1'
    assert math.isnan(out.status.crosswind_scale) and out.status.active_neighbours == ()


def test_mode_machine_parks_then_enters_the_requested_mode():
    modes = ModeMachine('tracing', park_until_odour=True, finding_available=False)
    assert modes.mode == MODE_PARKED and not modes.moving
    assert modes.update(0.0, 0.0, 50.0) == MODE_PARKED      # strictly above the threshold
    assert modes.update(0.1, 0.0, 50.0) == MODE_TRACING and modes.moving
    assert modes.request(MODE_PARKED) == (True, 'mode set to parked')
    assert modes.update(1.0, 0.0, 50.0) == MODE_TRACING    # back to the mode it left
    with pytest.raises(ValueError, match='finding'):
        ModeMachine('finding', True, finding_available=False)


def test_mode_machine_finding_switches_to_tracing_and_refuses_bad_requests():
    modes = ModeMachine('finding', park_until_odour=True, finding_available=True)
    assert modes.mode == MODE_FINDING                       # finding never parks
    assert modes.update(50.0, 0.0, 50.0) == MODE_FINDING
    assert modes.update(50.1, 0.0, 50.0) == MODE_TRACING    # 19.1 plume found
    assert modes.request(MODE_SOURCE_DECLARED)[0] is False
    assert modes.request(MODE_WINDLESS, windless_available=False)[0] is False
    assert modes.request(7)[0] is False and modes.mode == MODE_TRACING
    assert modes.request(MODE_STOPPED)[0] and not modes.moving


def test_source_declaration_needs_the_full_window_and_a_clear_ratio():
    test = SourceDeclaration()
    assert not any(test.update(t, 1.0, 10.0, 2.0, 0.3, 1.0) for t in (0.0, 1.0, 1.9))
    assert test.update(2.0, 1.0, 10.0, 2.0, 0.3, 1.0)       # window covered, 1 < 0.3 * 10
    test.update(2.1, math.nan, 10.0, 2.0, 0.3, 1.0)         # a missing mean clears it
    assert not test.update(2.2, 1.0, 10.0, 2.0, 0.3, 1.0)
    weak = SourceDeclaration()
    assert not any(weak.update(t, 0.1, 0.9, 1.0, 0.3, 1.0) for t in (0.0, 0.5, 1.0, 1.5))
    machine = ModeMachine('tracing', False, False)
    for t in (0.0, 1.0, 2.0):
        machine.check_declaration(t, 1.0, 10.0, 2.0, 0.3, 1.0)
    assert machine.mode == MODE_SOURCE_DECLARED and machine.source_declared
    assert machine.request(MODE_TRACING)[0] and not machine.source_declared
