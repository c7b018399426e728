"""TDMA ranging schedule (11.2.1) with lost replies."""

import pytest

from range_follower.core.tdma import RangingScheduler


def _drive(scheduler, replies, until=20.0, dt=0.1, latency=0.6):
    """Poll every dt; answer request k after ``latency`` s if replies(k) is True."""
    sent, due = [], []
    t = 0.0
    while t < until + 1e-9:
        for item in [d for d in due if d[0] <= t + 1e-9]:
            scheduler.on_reply(item[1], t)
            due.remove(item)
        request = scheduler.poll(t)
        if request is not None:
            sent.append((round(request.t, 6), request.leader_index))
            if replies(request.sequence):
                due.append((t + latency, request.leader_index))
        t = round(t + dt, 6)
    return sent


def test_alternates_every_two_seconds_without_losses():
    s = RangingScheduler(2.0, 1.5, 'alternate')
    sent = _drive(s, lambda k: True, until=10.0)
    assert sent == [(0.0, 0), (2.0, 1), (4.0, 0), (6.0, 1), (8.0, 0), (10.0, 1)]
    assert s.replies_missing == 0 and s.replies_received == 5   # the last is still pending


def test_alternate_policy_keeps_order_and_counts_lost_replies():
    s = RangingScheduler(2.0, 1.5, 'alternate')
    sent = _drive(s, lambda k: k != 2, until=10.0)              # request 2 (leader A) lost
    assert [leader for _, leader in sent] == [0, 1, 0, 1, 0, 1]
    assert s.replies_missing == 1
    assert s.missing_per_leader == [1, 0]


def test_stalest_policy_retries_the_leader_whose_reply_was_lost_once():
    s = RangingScheduler(2.0, 1.5, 'stalest')
    sent = _drive(s, lambda k: k != 2, until=12.0)
    # A, B, A(lost), A again, B, A, B
    assert [leader for _, leader in sent] == [0, 1, 0, 0, 1, 0, 1]


def test_stalest_policy_does_not_starve_the_other_leader():
    s = RangingScheduler(2.0, 1.5, 'stalest')
    sent = _drive(s, lambda k: False, until=14.0)    # nobody answers
    leaders = [leader for _, leader in sent]
    assert leaders.count(1) >= 3
    assert all(leaders[i:i + 3] != [leaders[i]] * 3 for i in range(len(leaders) - 2))
    assert s.replies_missing == len(sent) - 1       # the last one has not timed out yet


def test_timeout_counts_missing_before_next_slot_and_late_reply_is_ignored():
    s = RangingScheduler(2.0, 1.0, 'alternate')
    first = s.poll(0.0)
    assert first.leader_index == 0
    assert s.poll(0.5) is None
    assert s.on_reply(0, 1.2) is False              # after the 1.0 s timeout: late
    assert s.replies_missing == 1
    assert s.on_reply(1, 1.2) is False              # nobody asked leader B


def test_late_poll_keeps_the_slot_grid():
    s = RangingScheduler(2.0, 1.5)
    assert s.poll(0.0) is not None
    assert s.poll(4.3) is not None                  # a late call still sends one request
    assert s.poll(5.9) is None
    assert s.poll(6.0) is not None                  # next slot on the 2 s grid


@pytest.mark.parametrize('kwargs, field', [
    (dict(slot_period=0.0), 'ranging_period'),
    (dict(reply_timeout=3.0), 'reply_timeout'),
    (dict(policy='random'), 'ranging_policy'),
])
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        RangingScheduler(**kwargs)
