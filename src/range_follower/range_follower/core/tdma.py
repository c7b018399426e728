"""Time-multiplexed ranging requests to the two leaders (thesis 11.2.1).

Transmissions cannot overlap on the shared acoustic channel, so the follower queries one
leader per slot: "each leader is queried every 2 s, so a complete range information update
occurs every 4 s -- longer in the event of packet loss".

Two policies:

- ``alternate`` (thesis): A, B, A, B, ... regardless of losses.
- ``stalest``: ask the leader whose last reply is oldest. Without losses this is the same
  sequence; after a lost reply it asks the same leader again (once), so one range does not
  go 8 s without an update. (Not in the thesis; offered because the lagoon trials found packet
  loss important, 12.3.)

A request whose reply has not arrived ``reply_timeout`` seconds after it was sent, or by the
start of the next slot, is counted as missing. A reply that arrives after that is ignored by
the schedule (the range itself may still be used by the caller).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional

POLICIES = ('alternate', 'stalest')


@dataclass(frozen=True)
class RangingRequest:
    """One scheduled ranging request.

    Attributes
    ----------
    leader_index : int
        0 for leader A, 1 for leader B.
    t : float
        Slot start time (s).
    sequence : int
        Running request number.
    """

    leader_index: int
    t: float
    sequence: int


class RangingScheduler:
    """Slot clock for the alternating ranging requests.

    Parameters
    ----------
    slot_period : float
        Seconds between consecutive requests (thesis 2 s).
    reply_timeout : float
        Seconds after a request after which its reply counts as lost (<= slot_period).
    policy : str
        ``'alternate'`` or ``'stalest'``.
    leaders : int
        Number of leaders polled (2 in Part III).
    """

    def __init__(self, slot_period: float = 2.0, reply_timeout: float = 1.5,
                 policy: str = 'alternate', leaders: int = 2) -> None:
        if slot_period <= 0.0:
            raise ValueError('ranging_period: must be > 0 s')
        if not 0.0 < reply_timeout <= slot_period:
            raise ValueError('reply_timeout: must be in (0, ranging_period]')
        if policy not in POLICIES:
            raise ValueError(f'ranging_policy: must be one of {POLICIES}, got {policy!r}')
        self.slot_period = slot_period
        self.reply_timeout = reply_timeout
        self.policy = policy
        self.leaders = leaders
        self.pending: Optional[RangingRequest] = None
        self.next_slot_t: Optional[float] = None
        self.sequence = 0
        self.replies_missing = 0
        self.replies_received = 0
        self.missing_per_leader: List[int] = [0] * leaders
        self._last_reply_t: List[float] = [-float('inf')] * leaders
        self._next_alternate = 0
        self._last_asked = -1
        self._consecutive = 0

    def _expire(self, t: float) -> None:
        if self.pending is not None and t >= self.pending.t + self.reply_timeout:
            self.replies_missing += 1
            self.missing_per_leader[self.pending.leader_index] += 1
            self.pending = None

    def poll(self, t: float) -> Optional[RangingRequest]:
        """Return the request to send now, if a slot starts at or before ``t`` (s).

        Call it at least once per control step. Expired requests are counted as missing.
        """
        self._expire(t)
        if self.next_slot_t is None:
            self.next_slot_t = t
        if t < self.next_slot_t:
            return None
        if self.pending is not None:       # next slot started before the timeout
            self.replies_missing += 1
            self.missing_per_leader[self.pending.leader_index] += 1
            self.pending = None
        if self.policy == 'alternate':
            leader = self._next_alternate
            self._next_alternate = (leader + 1) % self.leaders
        else:
            # oldest reply first; ties go to the leader asked least recently in the rotation
            order = [(self._last_reply_t[i], (i - self._next_alternate) % self.leaders, i)
                     for i in range(self.leaders)]
            leader = min(order)[2]
            if leader == self._last_asked and self._consecutive >= 2:
                # at most one immediate retry, so a silent leader cannot starve the other
                leader = (leader + 1) % self.leaders
            self._next_alternate = (leader + 1) % self.leaders
        self._consecutive = self._consecutive + 1 if leader == self._last_asked else 1
        self._last_asked = leader
        request = RangingRequest(leader, float(t), self.sequence)
        self.sequence += 1
        self.pending = request
        # keep the slot grid even if poll() is called late
        while self.next_slot_t <= t:
            self.next_slot_t += self.slot_period
        return request

    def on_reply(self, leader_index: int, t: float) -> bool:
        """Record a reply from ``leader_index`` at ``t`` (s).

        Returns
        -------
        bool
            True if it answers the pending request, False if unexpected or late.
        """
        self._expire(t)
        if self.pending is None or self.pending.leader_index != leader_index:
            return False
        self.pending = None
        self.replies_received += 1
        self._last_reply_t[leader_index] = float(t)
        return True
