"""topic_probe: what one host sees of a training run, as JSON lines (for multi-host runs).

  subscribes episode_results, training_stats, policy_weights (latched)
             and, with clock_topic, that clock (one line a wall second)
  parameters out: the file to append to ('' = stdout); clock_topic: a rosgraph_msgs/Clock
             topic ('' = none), e.g. an actor host's /<host>/clock

One line per message: {"topic", "wall" (s), "host", ...}; policy weights also carry
"latency_s", the wall time from their publication (DDS source timestamp) to this host.
The multi-host test and `make bench-scale` run one probe per host, inside its namespace.
"""

from __future__ import annotations

import json
import socket
import sys
import time

from rclpy.node import Node

from rl_nav_common.node_main import run
from rl_nav_common.qos import LATCHED, SENSOR, STREAM
from rl_nav_msgs.msg import EpisodeResult, PolicyWeights, TrainingStats
from rosgraph_msgs.msg import Clock


class TopicProbe(Node):
    def __init__(self):
        super().__init__('topic_probe')
        out = self.declare_parameter('out', '').value
        self.file = open(out, 'a') if out else sys.stdout
        self.host = socket.gethostname()
        self.create_subscription(EpisodeResult, '/episode_results', self._on_result, STREAM)
        self.create_subscription(TrainingStats, '/training_stats', self._on_stats, STREAM)
        self.create_subscription(PolicyWeights, '/policy_weights', self._on_weights, LATCHED)
        clock = self.declare_parameter('clock_topic', '').value
        self.last_clock = 0.0
        if clock:
            self.create_subscription(Clock, clock, self._on_clock, SENSOR)

    def _write(self, topic: str, **fields):
        self.file.write(json.dumps({'topic': topic, 'wall': time.time(), 'host': self.host,
                                    **fields}) + '\n')
        self.file.flush()

    def _on_result(self, m: EpisodeResult):
        self._write('episode_results', robot=m.robot_id, outcome=int(m.outcome),
                    policy_version=int(m.policy_version), ret=float(m.episode_return),
                    steps=int(m.steps), deterministic=bool(m.deterministic))

    def _on_stats(self, m: TrainingStats):
        self._write('training_stats', env_steps=int(m.env_steps),
                    gradient_steps=int(m.gradient_steps), policy_version=int(m.policy_version),
                    lost=int(m.transitions_lost), dropped=int(m.transitions_dropped),
                    success_rate=float(m.success_rate), episodes=int(m.episodes),
                    publishers=list(m.publishers),
                    publisher_transitions=[int(v) for v in m.publisher_transitions],
                    publisher_lost=[int(v) for v in m.publisher_lost])

    def _on_weights(self, m: PolicyWeights, info):
        published = info.get('source_timestamp') or 0
        self._write('policy_weights', version=int(m.version), trainer_id=m.trainer_id,
                    layout=m.observation_layout,
                    latency_s=(time.time_ns() - published) / 1e9 if published else None)

    def _on_clock(self, m: Clock):
        if time.time() - self.last_clock >= 1.0:
            self.last_clock = time.time()
            self._write('clock', sim_s=m.clock.sec + m.clock.nanosec * 1e-9)

    def close(self) -> str:
        if self.file is not sys.stdout:
            self.file.close()
        return 'probe closed'


def main(args=None):
    run(TopicProbe, 'topic_probe', args)


if __name__ == '__main__':
    main()
