"""The agent's held publishers (nodes/transition_sender.py) over DDS: what is published
before enough readers have matched is held, then sent in order to every one of them, so a
recorder that matches first cannot take the first transitions away from a trainer."""

import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from rl_nav_agent.nodes.transition_sender import HeldPublisher
from rl_nav_msgs.msg import EpisodeResult

pytestmark = pytest.mark.ros

QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def spin_until(executor, condition, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return condition()


@pytest.fixture
def ros():
    """(context, executor) of a private rclpy context, shut down after the test."""
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    yield context, executor
    executor.shutdown()
    rclpy.shutdown(context=context)


def test_held_messages_wait_for_every_reader_asked_for(ros):
    context, executor = ros
    node = rclpy.create_node('held_publisher', context=context)
    readers = rclpy.create_node('held_readers', context=context)
    executor.add_node(node)
    executor.add_node(readers)
    held = HeldPublisher(node, EpisodeResult, 'held_results', QOS, readers=2)
    got = {'first': [], 'second': []}

    def reader(name):
        readers.create_subscription(EpisodeResult, 'held_results',
                                    lambda m: got[name].append(m.episode_id), QOS)

    reader('first')
    assert spin_until(executor, lambda: held.pub.get_subscription_count() == 1)
    for i in range(5):
        held.publish(EpisodeResult(episode_id=i))
    spin_until(executor, lambda: got['first'], timeout=1.0)
    assert len(held.held) == 5 and got['first'] == []    # one reader of two: held
    reader('second')
    assert spin_until(executor, lambda: held.pub.get_subscription_count() == 2)
    held.publish(EpisodeResult(episode_id=5))
    assert not held.held
    assert spin_until(executor, lambda: len(got['first']) == len(got['second']) == 6)
    assert got['first'] == got['second'] == list(range(6))
    with pytest.raises(ValueError, match='readers'):
        HeldPublisher(node, EpisodeResult, 'held_results', QOS, readers=0)


def test_one_reader_releases_what_was_held_by_default(ros):
    context, executor = ros
    node = rclpy.create_node('held_default', context=context)
    executor.add_node(node)
    held = HeldPublisher(node, EpisodeResult, 'held_default_results', QOS)
    held.publish(EpisodeResult(episode_id=7))           # nobody yet: held
    assert len(held.held) == 1
    got = []
    node.create_subscription(EpisodeResult, 'held_default_results',
                             lambda m: got.append(m.episode_id), QOS)
    assert spin_until(executor, lambda: held.pub.get_subscription_count() == 1)
    held.release()
    assert spin_until(executor, lambda: got == [7])
