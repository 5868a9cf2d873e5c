"""Matching one robot's scan, odometry and contact messages into control steps.

Pure: the agent node feeds each message as (part, stamp in ns, message) and acts on the
complete steps returned, a dict {'scan': m, 'odom': m[, 'contact': m]}.

- StampSync (sync:=stamp, lockstep simulators): a step is the scan, odometry and contact
  (when expected) of one stamp. Partial steps left behind by lost messages are pruned.
- LatestSync (sync:=latest, drivers and free-running simulators): one step per scan,
  completed by the first odometry (and contact) stamped at most max_age from the scan that
  is not older than it, or else arrived after it. A newer scan replaces one still waiting;
  such a skipped scan is counted in `skipped`.

`expects_contact()` tells whether this robot's steps include a contact message (it can
change at run time, when a contact publisher appears).
"""

from __future__ import annotations

from typing import Callable

MAX_PENDING = 20        # partial steps kept (a cap: the oldest are dropped, down to half)


class StampSync:
    def __init__(self, expects_contact: Callable[[], bool], max_pending: int = MAX_PENDING):
        self.expects_contact = expects_contact
        self.max_pending = max(int(max_pending), 2)
        self.pending: dict[int, dict] = {}      # stamp -> {part: message}
        self.skipped = 0
        self.pruned = 0                         # partial steps dropped by the cap

    def add(self, part: str, stamp_ns: int, msg) -> dict | None:
        entry = self.pending.setdefault(stamp_ns, {})
        entry[part] = msg
        if 'scan' in entry and 'odom' in entry and (
                'contact' in entry or not self.expects_contact()):
            for old in [k for k in self.pending if k <= stamp_ns]:
                del self.pending[old]
            return entry
        if len(self.pending) > self.max_pending:    # stale partial steps (lost messages)
            for old in sorted(self.pending)[:-(self.max_pending // 2)]:
                del self.pending[old]
                self.pruned += 1
        return None

    def on_reset(self):
        """A reset was requested: what is pending belongs to the old episode."""
        self.pending.clear()

    def drop_scan_before(self, stamp_ns: int):
        """Nothing waits across a reset here (on_reset cleared it)."""


class LatestSync:
    def __init__(self, expects_contact: Callable[[], bool], max_age_ns: int):
        self.expects_contact = expects_contact
        self.max_age_ns = max_age_ns
        self.latest: dict[str, tuple] = {}      # part -> (message, stamp, arrival number)
        self.used = {'odom'}                    # parts the last step took
        self.arrivals = 0
        self.skipped = 0

    def add(self, part: str, stamp_ns: int, msg) -> dict | None:
        self.arrivals += 1
        if part == 'scan':
            if self.latest.get('scan') is not None and 'odom' not in self.used:
                self.skipped += 1               # the waiting scan never found odometry
            self.used = set()
        self.latest[part] = (msg, stamp_ns, self.arrivals)
        scan = self.latest.get('scan')
        if scan is None:
            return None
        _, t_scan, scan_arrival = scan
        parts = ['odom'] + (['contact'] if self.expects_contact() else [])
        entry = {'scan': scan[0]}
        for name in parts:
            got = self.latest.get(name)
            if got is None:
                return None
            other, t, arrival = got
            if abs(t - t_scan) > self.max_age_ns or (t < t_scan and arrival < scan_arrival):
                return None
            entry[name] = other
        self.latest['scan'] = None              # this scan's step is made
        self.used = set(entry)
        return entry

    def on_reset(self):
        """A reset was requested: a scan still waiting is the old episode's."""
        self.latest.pop('scan', None)

    def drop_scan_before(self, stamp_ns: int):
        """The reset's answer came: a waiting scan stamped before it was stepped before
        the reset (not a simulator restart)."""
        waiting = self.latest.get('scan')
        if waiting is not None and waiting[1] < stamp_ns:
            self.latest.pop('scan')


def make_sync(mode: str, expects_contact: Callable[[], bool], max_age_ns: int,
              max_pending: int = MAX_PENDING):
    if mode == 'stamp':
        return StampSync(expects_contact, max_pending)
    if mode == 'latest':
        return LatestSync(expects_contact, max_age_ns)
    raise ValueError(f"sync {mode!r} is not 'stamp' or 'latest'")
