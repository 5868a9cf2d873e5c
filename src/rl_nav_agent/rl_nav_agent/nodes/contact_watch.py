"""Whether a robot's steps include a contact message (agent parameter use_contact)."""

from __future__ import annotations

import time

GRAPH_PERIOD = 1.0      # wall s between looks at the graph (not on every step)


class ContactWatch:
    """'contact' or 'scan' decide once; 'auto' expects contact messages once one has been
    seen or a publisher of the topic exists (looked up at most every GRAPH_PERIOD)."""

    def __init__(self, node, topic: str, mode: str):
        self.node, self.mode = node, mode
        self.topic = node.resolve_topic_name(topic)
        self.seen = False
        self._published = False
        self._checked = -1e9

    def expected(self) -> bool:
        if self.mode != 'auto':
            return self.mode == 'contact'
        if self.seen:
            return True
        now = time.monotonic()
        if now - self._checked > GRAPH_PERIOD:
            self._checked = now
            self._published = self.node.count_publishers(self.topic) > 0
        return self._published
