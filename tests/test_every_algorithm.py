"""Every algorithm through ROS: a trainer_node per algorithm (each in its own namespace)
takes transition batches on its topic, sends policy weights back, and the policy version
advances; the weights build into the agent's actor and act. One more SAC trainer runs with
her:=true: it stores relabelled copies with the layouts the transitions carry, and says
that these synthetic transitions do not match the layouts they are stamped with. PPO's
trainer (an update per 64 transitions, far fewer than checkpoint_every) checkpoints by time
(checkpoint_period) while it runs."""

import time

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_msgs.msg import PolicyWeights, TrainingStats, Transition, TransitionBatch
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.nodes.messages import msg_to_bundle
from rl_nav_agent.training.learner import ALGORITHMS, HER_K, ON_POLICY

pytestmark = [pytest.mark.ros, pytest.mark.alone]

STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
SMALL = ['-p', 'hidden:=[16, 16]', '-p', 'learning_starts:=64', '-p', 'batch_size:=32',
         '-p', 'publish_every:=16', '-p', 'n_steps:=64', '-p', 'epochs:=2',
         '-p', 'minibatch_size:=32', '-p', 'q_updates:=8', '-p', 'stats_period:=0.5',
         '-p', 'tensorboard:=false']


class Feed:
    """Synthetic transitions into one trainer, tagged with the newest policy version."""

    def __init__(self, node, namespace: str, rng, layouts=('', '')):
        self.rng, self.layouts = rng, layouts
        self.pub = node.create_publisher(TransitionBatch, f'/{namespace}/transition_batches',
                                         STREAM)
        self.weights, self.stats = [], []
        node.create_subscription(PolicyWeights, f'/{namespace}/policy_weights',
                                 self.weights.append, LATCHED)
        node.create_subscription(TrainingStats, f'/{namespace}/training_stats',
                                 self.stats.append, STREAM)
        self.sequence = 0

    def send(self, n: int = 16):
        version = self.weights[-1].version if self.weights else 0
        batch = TransitionBatch()
        for _ in range(n):
            obs = self.rng.uniform(0, 1, 25).astype(np.float32)
            # a robot 0.4 m further along x each step, beyond the goal tolerance, so that
            # HER draws no goal it already stood at (core/her.py gives those no copy)
            x = 0.4 * (self.sequence % 50)
            batch.transitions.append(Transition(
                pose=[x, 0.0, 0.0], next_pose=[x + 0.4, 0.0, 0.0], goal=[30.0, 0.0],
                robot_id='robot_0', sequence=self.sequence, step=self.sequence % 50,
                observation_layout=self.layouts[0], reward_layout=self.layouts[1],
                episode_id=self.sequence // 50,
                observation=obs.tolist(),
                action=self.rng.uniform(-1, 1, 2).astype(np.float32).tolist(),
                reward=float(self.rng.normal()), next_observation=obs.tolist(),
                terminated=False, truncated=self.sequence % 50 == 49,
                policy_version=version, log_prob=-1.5, value=float('nan')))
            self.sequence += 1
        self.pub.publish(batch)

    def versions(self) -> list[int]:
        return [w.version for w in self.weights]


def test_every_algorithm_learns_over_topics_and_sends_weights_back(ros_probe, tmp_path):
    assert {'trpo', 'qprop'} <= set(ALGORITHMS) and len(ALGORITHMS) == 8
    trainers = [RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-r', f'__ns:=/{a}', '-p', f'algorithm:={a}', '-p', f'run_dir:={tmp_path / a}',
        '-p', f"checkpoint_period:={1.0 if a == 'ppo' else 0.0}", *SMALL])
        for a in ALGORITHMS]
    her = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-r', '__ns:=/sac_her', '-p', f"run_dir:={tmp_path / 'sac_her'}", '-p', 'her:=true',
        '-p', 'n_step:=1', '-p', 'warn_period:=0.0', *SMALL])
    rng = np.random.default_rng(0)
    feeds = {a: Feed(ros_probe.node, a, rng) for a in ALGORITHMS}
    # the layouts of 20 sectors without passages (25 inputs) and the default reward
    her_feed = Feed(ros_probe.node, 'sac_her', rng,
                    ('s20r3.5g10f4.7124t0', 'dense:t0.3p1g10c10s0.01'))
    try:
        # HER: each finished 50-step episode is stored again HER_K times, relabelled

        def relabelled():
            her_feed.send()
            time.sleep(0.02)
            last = her_feed.stats[-1] if her_feed.stats else None
            return last is not None and last.env_steps >= 200 and \
                last.buffer_size >= last.env_steps + HER_K * 50 * (last.env_steps // 50 - 1)
        wait_for(relabelled, 120.0, message='relabelled transitions in the HER replay buffer')
        assert her_feed.stats[-1].buffer_size <= (1 + HER_K) * her_feed.stats[-1].env_steps
        wait_for(lambda: 'HER:' in her.output(), 10.0, message='the HER mismatch warning')
        assert 'is recomputed differently from what the agent sent' in her.output()
        assert 'not relabelled' not in her.output()

        def advanced():
            for feed in feeds.values():
                if len(set(feed.versions())) < 3:
                    feed.send()
            time.sleep(0.02)            # pace the synthetic publisher, not a simulation
            return all(len(set(f.versions())) >= 3 for f in feeds.values())
        try:
            wait_for(advanced, 120.0, message='three policy versions from every trainer')
        except AssertionError:
            raise AssertionError({a: (f.versions(), t.output()[-600:])
                                  for (a, f), t in zip(feeds.items(), trainers)
                                  if len(set(f.versions())) < 3}) from None
        # by time, not updates, and before the checkpoint that stopping writes
        wait_for((tmp_path / 'ppo' / 'checkpoint.pt').exists, 15.0,
                 message="the PPO trainer's checkpoint by checkpoint_period")
        assert not (tmp_path / 'a2c' / 'checkpoint.pt').exists()   # 0: by updates only
        for a, feed in feeds.items():
            versions = feed.versions()
            assert versions == sorted(versions), (a, versions)
            last = feed.weights[-1]
            assert last.algorithm == a and last.observation_dim == 25 and last.action_dim == 2
            assert last.gradient_steps > 0, a
            policy = Policy(25, 2, seed=0)
            policy.load(msg_to_bundle(last))
            action, _, _ = policy.act(np.full(25, 0.5, np.float32))
            assert np.all(np.isfinite(action)) and action.shape == (2,), a
            kind = 'gaussian' if a in ON_POLICY else ('squashed_gaussian' if a == 'sac'
                                                      else 'deterministic')
            assert policy.actor.kind == kind, a
    finally:
        codes = {a: p.stop() for a, p in zip(ALGORITHMS, trainers)}
        codes['sac_her'] = her.stop()
    assert codes == {a: 0 for a in [*ALGORITHMS, 'sac_her']}, {
        a: p.output()[-1500:] for a, p in zip([*ALGORITHMS, 'sac_her'], [*trainers, her])
        if codes[a] != 0}
