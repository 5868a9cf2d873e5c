"""Who sent each transition: streams, sequence gaps and per-publisher counts.

A stream is one robot of one agent process: `stream_key(publisher_id, robot_id)`. Its
Transition.sequence counts +1 per message; a jump is that many messages lost, a step back
is a restart of the agent. Streams of one publisher (an agent serving several robots, one
actor host) are summed in `by_publisher`, which the trainer publishes in TrainingStats so
that a multi-host run shows every actor host's share and losses.
"""

from __future__ import annotations

import time

SEP = '|'     # never in a ROS name; publisher ids are host names and node names


def stream_key(publisher_id: str, robot_id: str) -> str:
    """The key of one robot's stream; bags from before publisher_id key by robot alone."""
    return f'{publisher_id}{SEP}{robot_id}' if publisher_id else robot_id


def publisher_of(key: str) -> str:
    return key.split(SEP, 1)[0] if SEP in key else key


class SequenceTracker:
    """Counts messages missing from each stream's sequence (gaps), and restarts."""

    def __init__(self, clock=time.monotonic):
        self.last = {}                  # stream -> last sequence seen
        self.lost = 0
        self.restarts = 0
        self.clock = clock
        self.received = {}              # publisher -> transitions
        self.lost_by = {}               # publisher -> gaps
        self.seen_at = {}               # publisher -> clock() of its last transition

    def see(self, stream: str, sequence: int):
        who = publisher_of(stream)
        self.received[who] = self.received.get(who, 0) + 1
        self.seen_at[who] = self.clock()
        last = self.last.get(stream)
        if last is not None:
            if sequence > last + 1:
                self.lost += sequence - last - 1
                self.lost_by[who] = self.lost_by.get(who, 0) + sequence - last - 1
            elif sequence <= last:        # the publisher restarted its count
                self.restarts += 1
        self.last[stream] = sequence

    def by_publisher(self) -> list[tuple[str, int, int, float]]:
        """(publisher, transitions, lost, seconds since its last transition), sorted."""
        now = self.clock()
        return [(who, n, self.lost_by.get(who, 0), now - self.seen_at[who])
                for who, n in sorted(self.received.items())]
