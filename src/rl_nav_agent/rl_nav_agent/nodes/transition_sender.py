"""Publishing the agent's transitions and episode results: transitions batched into
TransitionBatch messages (or single Transitions with batch size 1)."""

from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import QoSProfile

from rl_nav_common.qos import STREAM
from rl_nav_msgs.msg import EpisodeResult, Transition, TransitionBatch


class TransitionSender:
    def __init__(self, node, batch_size: int, depth: int = STREAM.depth):
        """depth: messages kept per publisher for a subscriber that has not acknowledged
        them yet (a trainer behind a slow or broken link); older ones are dropped, and the
        trainer counts them from the gap in the sequence."""
        self.node, self.batch_size = node, batch_size
        qos = QoSProfile(depth=depth, reliability=STREAM.reliability)
        self.transition_pub = node.create_publisher(Transition, 'transitions', qos)
        self.batch_pub = node.create_publisher(TransitionBatch, 'transition_batches', qos)
        self.result_pub = node.create_publisher(EpisodeResult, 'episode_results', qos)
        self.batch = []

    def send(self, msg: Transition):
        if self.batch_size <= 1:
            self.transition_pub.publish(msg)
            return
        self.batch.append(msg)
        if len(self.batch) >= self.batch_size:
            self.flush()

    def flush(self):
        if self.batch:
            out = TransitionBatch(transitions=self.batch)
            out.header.stamp = self.batch[-1].header.stamp
            self.batch_pub.publish(out)
            self.batch = []

    def result(self, msg: EpisodeResult):
        self.flush()
        self.result_pub.publish(msg)

    def flush_and_wait(self, timeout: float) -> bool:
        """Send what is batched and wait (bounded) until subscribers acknowledged it: a
        process that exits right after publishing can lose it. False, with a warning, if
        some subscriber did not acknowledge in time."""
        self.flush()
        late = [pub.topic_name for pub in (self.result_pub, self.batch_pub, self.transition_pub)
                if not pub.wait_for_all_acked(Duration(seconds=timeout))]
        if late:
            self.node.get_logger().warning(
                f'not acknowledged within {timeout} s on {late}: a subscriber may have '
                'missed the last messages')
        return not late
