"""trainer_node: learns from the transitions agents publish and sends policy weights back.

  subscribes transitions (rl_nav_msgs/Transition, reliable, depth 1000),
             transition_batches (rl_nav_msgs/TransitionBatch, reliable, depth 1000),
             episode_results (rl_nav_msgs/EpisodeResult)
  publishes  policy_weights (rl_nav_msgs/PolicyWeights, reliable + transient local),
             training_stats (rl_nav_msgs/TrainingStats)
Checkpoints go to <run_dir>/checkpoint.pt (atomically); on start the trainer resumes from
it. Statistics go to <run_dir>/metrics.csv and <run_dir>/learning_curve.png.
"""

from __future__ import annotations

import collections
import os
import pathlib
import time

import numpy as np
import rclpy
import torch
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from rl_nav_msgs.msg import (EpisodeResult, PolicyWeights, TrainingStats, Transition,
                             TransitionBatch)
from rl_nav_agent import shutdown
from rl_nav_agent.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from rl_nav_agent.learner import LearnerConfig, make_learner
from rl_nav_agent.messages import bundle_to_msg
from rl_nav_agent.metrics import MetricsLog, plot_learning_curve
from rl_nav_agent.ros_params import declare

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)

PARAMS = [
    ('algorithm', 'sac', 'Learning algorithm: sac, td3, ddpg (off-policy, replay buffer) or '
     'ppo, a2c, reinforce (on-policy, current policy version only)'),
    ('run_dir', 'runs/default', 'Folder for checkpoint.pt, metrics.csv, learning_curve.png'),
    ('resume', True, 'Resume from <run_dir>/checkpoint.pt when it exists'),
    ('seed', 0, 'Seed of network initialisation and replay sampling'),
    ('buffer_size', 300_000, 'Replay buffer capacity, transitions'),
    ('learning_starts', 2_000, 'Transitions received before the first update'),
    ('updates_per_step', 1.0, 'Gradient updates per received transition (UTD ratio)'),
    ('batch_size', 256, 'Minibatch size'),
    ('hidden', [256, 256], 'Hidden layer widths of actor and critics'),
    ('gamma', 0.99, 'Discount factor'),
    ('tau', 0.005, 'Polyak averaging factor of target networks'),
    ('learning_rate', 3e-4, 'Adam learning rate'),
    ('n_steps', 2048, 'On-policy: transitions per update (all robots together)'),
    ('epochs', 10, 'PPO: passes over each rollout'),
    ('minibatch_size', 64, 'PPO: minibatch size'),
    ('publish_every', 200, 'Publish policy weights every this many updates'),
    ('checkpoint_every', 2_000, 'Write a checkpoint every this many updates'),
    ('stats_period', 2.0, 'Seconds (wall) between training statistics'),
    ('max_updates_per_tick', 4, 'Updates per timer tick; transitions are taken between ticks'),
    ('warm_start_bags', [''], 'Recordings (bags or folders of splits) whose transitions '
     'pre-fill the replay buffer of an off-policy learner ([\'\'] = none)'),
    ('torch_threads', 1, 'torch intra-op threads'),
    ('tensorboard', True, 'Also log to <run_dir>/tensorboard when tensorboard is installed'),
]


class TrainerNode(Node):
    def __init__(self):
        super().__init__('trainer')
        self.p = p = declare(self, PARAMS)
        torch.set_num_threads(int(p['torch_threads']))
        self.cfg = LearnerConfig(
            algorithm=p['algorithm'], buffer_size=p['buffer_size'],
            learning_starts=p['learning_starts'], updates_per_step=p['updates_per_step'],
            batch_size=p['batch_size'], hidden=tuple(p['hidden']), gamma=p['gamma'],
            tau=p['tau'], lr=p['learning_rate'], seed=p['seed'], n_steps=p['n_steps'],
            epochs=p['epochs'], minibatch_size=p['minibatch_size'])
        self.run_dir = pathlib.Path(p['run_dir'])
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.checkpoint_path = self.run_dir / 'checkpoint.pt'
        self.learner = None
        self.results = collections.deque(maxlen=100)
        self.episodes = 0
        self.dropped = 0
        self.last_published = 0
        self.last_checkpoint = 0
        self.metrics = MetricsLog(self.run_dir / 'metrics.csv')
        self.tensorboard = None
        if p['tensorboard']:
            try:   # optional: only where the tensorboard package is installed
                from torch.utils.tensorboard import SummaryWriter
                self.tensorboard = SummaryWriter(str(self.run_dir / 'tensorboard'))
            except ImportError:
                self.get_logger().info('tensorboard not installed: CSV and PNG only')
        self.weights_pub = self.create_publisher(PolicyWeights, 'policy_weights', LATCHED)
        self.stats_pub = self.create_publisher(TrainingStats, 'training_stats', STREAM)
        # Agents send batches (TransitionBatch on transition_batches) or single transitions;
        # the update timer does a few updates per tick so that the subscriptions are served
        # between ticks: a learner slower than the agents lags behind (fewer updates per
        # step) rather than letting DDS drop transitions.
        self.create_subscription(Transition, 'transitions', self._on_transition, STREAM)
        self.create_subscription(TransitionBatch, 'transition_batches', self._on_batch, STREAM)
        self.create_subscription(EpisodeResult, 'episode_results', self._on_result, STREAM)
        self.create_timer(0.002, self._train)
        self.create_timer(p['stats_period'], self._stats)
        self._started = time.monotonic()
        if p['resume'] and self.checkpoint_path.exists():
            self._resume()
        bags = [b for b in p['warm_start_bags'] if b]
        if bags and self.learner is None:   # the bag's transitions tell the dimensions
            from rl_nav_agent.bag_replay import iter_transitions
            first = next(iter_transitions(bags), None)
            if first is None:
                self.get_logger().warning(f'warm_start_bags {bags}: no transition recorded')
            else:
                self._make_learner(len(first.observation), len(first.action))
        self.get_logger().info(f"{p['algorithm']} trainer, run folder {self.run_dir}"
                               + (f', resumed at {self.learner.updates} updates'
                                  if self.learner else ''))

    # ---- learner ----------------------------------------------------------------------
    def _make_learner(self, obs_dim: int, act_dim: int):
        self.learner = make_learner(self.cfg, obs_dim, act_dim)
        bags = [b for b in self.p['warm_start_bags'] if b]
        if bags and hasattr(self.learner.buffer, 'obs'):
            from rl_nav_agent.bag_replay import fill_replay_buffer
            n = fill_replay_buffer(self.learner.buffer, bags)
            self.get_logger().info(f'replay buffer warm-started with {n} transitions from '
                                   f'{bags}')
        elif bags:
            self.get_logger().warning('warm_start_bags ignored: on-policy learners use only '
                                      'their own current data')
        if not getattr(self.learner.algo, 'off_policy', True) and self.learner.version == 0:
            self._publish_weights()       # on-policy: agents must act with version 1

    def _resume(self):
        try:
            state = load_checkpoint(self.checkpoint_path)
            self._make_learner(int(state['obs_dim']), int(state['act_dim']))
            self.learner.restore(state)
        except (CheckpointError, ValueError, KeyError) as exc:
            kept = self.checkpoint_path.with_name(f'checkpoint.unreadable-{int(time.time())}.pt')
            os.replace(self.checkpoint_path, kept)
            self.learner = None
            self.get_logger().error(f'cannot resume: {exc}; kept the file as {kept.name} and '
                                    'starting from scratch')
            return
        self.last_published = self.last_checkpoint = self.learner.updates
        self._publish_weights()

    def _on_batch(self, msg: TransitionBatch):
        for t in msg.transitions:
            self._on_transition(t)

    def _on_transition(self, msg: Transition):
        if self.learner is None:
            self._make_learner(len(msg.observation), len(msg.action))
        ok = self.learner.add(msg.robot_id, msg.sequence, msg.observation, msg.action,
                              msg.reward, msg.next_observation, msg.terminated,
                              msg.truncated, msg.policy_version, msg.log_prob)
        if not ok:
            self.get_logger().warning(
                f'dropped a malformed transition from {msg.robot_id!r} (seq {msg.sequence})',
                throttle_duration_sec=5.0)

    def _on_result(self, msg: EpisodeResult):
        self.episodes += 1
        self.results.append((msg.outcome, msg.episode_return))

    def _train(self):
        if self.learner is None:
            return
        n = min(self.learner.updates_due(), self.p['max_updates_per_tick'])
        if n:
            self.learner.update(n)
            if not getattr(self.learner.algo, 'off_policy', True):
                self._publish_weights()   # each on-policy update makes a new version
        u = self.learner.updates
        if u and u - self.last_published >= self.p['publish_every'] and \
                getattr(self.learner.algo, 'off_policy', True):
            self._publish_weights()
        if u and u - self.last_checkpoint >= self.p['checkpoint_every']:
            self.save()

    def _publish_weights(self):
        bundle = self.learner.policy()
        self.weights_pub.publish(bundle_to_msg(bundle, self.get_clock().now().to_msg()))
        self.last_published = self.learner.updates

    def save(self):
        if self.learner is None:
            return
        save_checkpoint(self.checkpoint_path, self.learner.state())
        self.last_checkpoint = self.learner.updates

    # ---- statistics -------------------------------------------------------------------
    def _stats(self):
        if self.learner is None:
            return
        outcomes = [o for o, _ in self.results]
        n = max(len(outcomes), 1)
        row = {
            'wall_time': round(time.monotonic() - self._started, 2),
            'env_steps': self.learner.env_steps, 'gradient_steps': self.learner.updates,
            'policy_version': self.learner.version, 'episodes': self.episodes,
            'success_rate': round(outcomes.count(EpisodeResult.OUTCOME_GOAL_REACHED) / n, 4),
            'collision_rate': round(outcomes.count(EpisodeResult.OUTCOME_COLLISION) / n, 4),
            'mean_return': round(float(np.mean([r for _, r in self.results]))
                                 if self.results else 0.0, 4),
            'updates_per_second': round(self.learner.updates_per_second, 1),
            'transitions_lost': self.learner.sequences.lost}
        row.update({k: round(v, 5) for k, v in self.learner.last_stats.items()})
        self.metrics.write(row)
        if self.tensorboard is not None:
            for key, value in row.items():
                if key not in ('wall_time', 'env_steps'):
                    self.tensorboard.add_scalar(key, float(value), self.learner.env_steps)
        msg = TrainingStats()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.algorithm = self.cfg.algorithm
        msg.policy_version = self.learner.version
        msg.gradient_steps = self.learner.updates
        msg.env_steps = self.learner.env_steps
        msg.transitions_lost = self.learner.sequences.lost
        msg.transitions_dropped = self.learner.rejected + getattr(self.learner, 'dropped', 0)
        msg.buffer_size = len(self.learner.buffer)
        msg.episodes = self.episodes
        msg.success_rate = float(row['success_rate'])
        msg.collision_rate = float(row['collision_rate'])
        msg.mean_return = float(row['mean_return'])
        msg.updates_per_second = float(self.learner.updates_per_second)
        msg.loss_names = list(self.learner.last_stats)
        msg.loss_values = [float(v) for v in self.learner.last_stats.values()]
        self.stats_pub.publish(msg)

    def summary(self) -> str:
        if self.learner is None:
            return 'no transition received'
        return (f'{self.learner.env_steps} transitions, {self.learner.updates} updates, '
                f'policy v{self.learner.version}, {self.learner.sequences.lost} lost, '
                f'checkpoint {self.checkpoint_path}')

    def close(self):
        self.save()
        self.metrics.close()
        if self.tensorboard is not None:
            self.tensorboard.close()
        try:
            plot_learning_curve(self.run_dir / 'metrics.csv', self.run_dir / 'learning_curve.png')
        except Exception as exc:   # a plot must never cost the checkpoint
            self.get_logger().warning(f'learning curve not drawn: {exc}')


def main(args=None):
    shutdown.init(args)
    node = None
    try:
        node = TrainerNode()
        shutdown.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        rclpy.logging.get_logger('trainer').fatal(str(exc))
        raise SystemExit(2)
    finally:
        if node is not None:
            node.close()
            node.get_logger().info(node.summary())
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
