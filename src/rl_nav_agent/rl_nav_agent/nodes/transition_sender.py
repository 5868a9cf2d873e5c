"""Publishing the agent's transitions and episode results: transitions batched into
TransitionBatch messages of BATCH_SIZE (sent when full, at episode ends and on the agent's
0.5 s flush timer). The trainer takes single rl_nav_msgs/Transition messages on
`transitions` too, from other publishers; this one sends batches.

The topics are volatile: what is published while no reader has matched is gone, and a
trainer started after the agent (or restarted) would never see the first transitions, with
no gap to count them by. So each publisher holds its messages while it has no matched
subscriber, up to `depth` of them (the oldest dropped beyond, counted and logged), and
sends them, in order, with the first message after one matches. A subscriber that is not a
trainer (a recorder) matching first would release them too: where several readers must
each get everything, `readers` (agent parameter transition_readers) says how many must have
matched before anything held is sent.
"""

from __future__ import annotations

import collections
import time

from rclpy.duration import Duration
from rclpy.qos import QoSProfile

from rl_nav_common.qos import STREAM
from rl_nav_msgs.msg import EpisodeResult, Transition, TransitionBatch


class HeldPublisher:
    """A publisher that holds its messages while fewer than `readers` subscribers have
    matched it."""

    def __init__(self, node, msg_type, topic: str, qos: QoSProfile, readers: int = 1):
        if readers < 1:
            raise ValueError(f'readers must be >= 1, got {readers}')
        self.readers = readers
        self.node, self.pub = node, node.create_publisher(msg_type, topic, qos)
        self.held = collections.deque(maxlen=qos.depth)
        self.dropped = 0            # held messages pushed out by newer ones
        self.topic_name = self.pub.topic_name

    def matched(self) -> bool:
        return self.pub.get_subscription_count() >= self.readers

    def publish(self, msg):
        if not self.matched():
            if not self.held:
                count = self.pub.get_subscription_count()
                self.node.get_logger().info(
                    (f'no subscriber on {self.topic_name} yet' if count == 0 else
                     f'{count} of {self.readers} subscribers on {self.topic_name} yet')
                    + f': holding up to {self.held.maxlen} messages until '
                    + ('one matches' if self.readers == 1 else 'they match'))
            if len(self.held) == self.held.maxlen:
                self.dropped += 1
                self.node.get_logger().warning(
                    f'{self.topic_name}: still too few subscribers, {self.dropped} held '
                    'message(s) '
                    'dropped, oldest first', throttle_duration_sec=5.0)
            self.held.append(msg)
            return
        self.release()
        self.pub.publish(msg)

    def release(self):
        """Send what is held, if enough subscribers have matched."""
        if self.held and self.matched():
            self.node.get_logger().info(
                f'{self.topic_name}: '
                + ('a subscriber' if self.readers == 1 else f'{self.readers} subscribers')
                + f' matched, sending the {len(self.held)} held message(s)')
            while self.held:
                self.pub.publish(self.held.popleft())

    def wait_for_all_acked(self, timeout: float) -> bool:
        """Whether every subscriber acknowledged what was sent, within `timeout` s. Held
        messages wait that long for a subscriber to match (a short evaluation can finish
        before discovery has); with none by then they are logged as never sent, and this
        is not counted as a failure: nobody was listening."""
        deadline = time.monotonic() + timeout
        while self.held and not self.matched() and time.monotonic() < deadline:
            time.sleep(0.05)
        self.release()
        if self.held and self.pub.get_subscription_count() > 0:
            # fewer readers than asked for matched in time: those present get it all
            self.node.get_logger().warning(
                f'{self.topic_name}: only {self.pub.get_subscription_count()} of '
                f'{self.readers} subscriber(s) matched; sending the {len(self.held)} held '
                'message(s) to them')
            while self.held:
                self.pub.publish(self.held.popleft())
        if self.held:
            self.node.get_logger().info(f'{self.topic_name}: {len(self.held)} held '
                                        'message(s) never sent: no subscriber matched')
            return True
        return self.pub.wait_for_all_acked(
            Duration(seconds=max(deadline - time.monotonic(), 0.1)))


# transitions per TransitionBatch: at a few hundred steps a second, tens of messages a second
# instead of hundreds
BATCH_SIZE = 16


class TransitionSender:
    def __init__(self, node, depth: int = STREAM.depth, readers: int = 1):
        """depth: messages kept per publisher for a subscriber that has not acknowledged
        them yet (a trainer behind a slow or broken link); older ones are dropped, and the
        trainer counts them from the gap in the sequence. readers: HeldPublisher's."""
        self.node = node
        qos = QoSProfile(depth=depth, reliability=STREAM.reliability)
        self.batch_pub = HeldPublisher(node, TransitionBatch, 'transition_batches', qos,
                                       readers)
        self.result_pub = HeldPublisher(node, EpisodeResult, 'episode_results', qos, readers)
        self.batch = []

    def send(self, msg: Transition):
        self.batch.append(msg)
        if len(self.batch) >= BATCH_SIZE:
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
        deadline = time.monotonic() + timeout       # one bound for the three publishers
        late = [pub.topic_name for pub in (self.result_pub, self.batch_pub)
                if not pub.wait_for_all_acked(max(deadline - time.monotonic(), 0.1))]
        if late:
            self.node.get_logger().warning(
                f'not acknowledged within {timeout} s on {late}: a subscriber may have '
                'missed the last messages')
        return not late
