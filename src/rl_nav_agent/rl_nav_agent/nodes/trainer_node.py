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
import socket
import time

import numpy as np
import torch
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from rl_nav_common.complaints import Complaints, kind_of
from rl_nav_common.node_main import ConfigError, run
from rl_nav_common.qos import LATCHED, STREAM
from rl_nav_common.ros_params import declare_table
from rl_nav_msgs.msg import (EpisodeResult, PolicyWeights, TrainingStats, Transition,
                             TransitionBatch)
from rl_nav_agent.core.observation import layout_has_stall
from rl_nav_agent.nodes.messages import bundle_to_msg
from rl_nav_agent.nodes.trainer_params import PARAMS, learner_config
from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from rl_nav_agent.training.learner import ON_POLICY, make_learner
from rl_nav_agent.training.metrics import MetricsLog, plot_learning_curve
from rl_nav_agent.training.tensorboard_log import TensorBoardLog
from rl_nav_agent.training.validation import usable, why_unusable


class TrainerNode(Node):
    def __init__(self):
        super().__init__('trainer')
        self.p = p = declare_table(self, PARAMS)
        self.complaints = Complaints(self.get_logger(), p['warn_period'])
        torch.set_num_threads(int(p['torch_threads']))
        self.cfg = learner_config(p)
        if p['her'] and p['algorithm'] in ON_POLICY:
            self.get_logger().warning('her ignored: on-policy learners relabel nothing')
        self.run_dir = pathlib.Path(p['run_dir'])
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.checkpoint_path = self.run_dir / 'checkpoint.pt'
        self._remove_torn_writes()
        self.learner = None
        resumed = (self._resumable() if p['resume'] and self.checkpoint_path.exists()
                   else None)             # checked before anything is written
        self.results = collections.deque(maxlen=100)
        self.episodes = 0
        self.dropped = 0
        self.last_published = 0
        self.last_checkpoint = 0
        self._intake_lag, self._taken, self.catch_up_ticks = 0.0, False, 0
        self.metrics = MetricsLog(self.run_dir / 'metrics.csv')
        self.tensorboard = None
        if p['tensorboard']:
            try:   # set-up installs tensorboard; an apt install may lack it
                self.tensorboard = TensorBoardLog(self.run_dir / 'tensorboard', '.trainer')
            except ImportError as exc:
                self.get_logger().warning(f'tensorboard not usable ({exc}): CSV and PNG only')
        self.trainer_id = socket.gethostname() + self.get_fully_qualified_name()
        self.layout_dropped = 0         # transitions of another observation layout
        self.dropped_batches = 0        # batches over max_batch_bytes, dropped unread
        self.weights_pub = self.create_publisher(PolicyWeights, 'policy_weights', LATCHED)
        self.stats_pub = self.create_publisher(TrainingStats, 'training_stats', STREAM)
        # Agents send batches (TransitionBatch on transition_batches) or single transitions;
        # the update timer does a few updates per tick so that the subscriptions are served
        # between ticks: a learner slower than the agents lags behind (fewer updates per
        # step) rather than letting DDS drop transitions.
        inbound = QoSProfile(depth=p['queue_depth'], reliability=ReliabilityPolicy.RELIABLE)
        self.create_subscription(Transition, 'transitions', self._on_transition, inbound)
        self.create_subscription(TransitionBatch, 'transition_batches', self._on_raw_batch,
                                 inbound, raw=True)
        self.create_subscription(EpisodeResult, 'episode_results', self._on_result, STREAM)
        steady = Clock(clock_type=ClockType.STEADY_TIME)    # housekeeping: wall time
        self.create_timer(0.002, self._train, clock=steady)
        self.create_timer(p['stats_period'], self._stats, clock=steady)
        self._started = self._checkpoint_time = time.monotonic()
        self._last_rate = None       # (monotonic s, env steps) of the last statistics row
        if resumed is not None:
            self._make_learner(resumed.obs_dim, resumed.act_dim, learner=resumed)
            self.last_published = self.last_checkpoint = self.learner.updates
            # a trainer that was killed may have published versions after its checkpoint
            # (each after at least one update): number on above all of them, so that
            # versions never repeat and agents and on-policy learners can trust them
            self.learner.version += p['checkpoint_every'] + p['max_updates_per_tick']
            self._publish_new_version()
        bags = [b for b in p['warm_start_bags'] + p['demonstration_bags'] if b]
        if bags and self.learner is None:   # the bags' transitions tell the dimensions
            from rl_nav_agent.bags.replay import iter_transitions
            first = next(iter_transitions(bags), None)
            if first is None:
                self.get_logger().warning(f'bags {bags}: no transition recorded')
            else:
                self._make_learner(len(first.observation), len(first.action))
                # the bags' layout is the run's: agents of another one are told so
                self.learner.observation_layout = getattr(first, 'observation_layout', '')
        self.get_logger().info(f"{p['algorithm']} trainer, run folder {self.run_dir}"
                               + (f', resumed at {self.learner.updates} updates and '
                                  f'{self.learner.env_steps} transitions as policy '
                                  f'v{self.learner.version}' if resumed is not None else ''))

    # ---- learner ----------------------------------------------------------------------
    def _make_learner(self, obs_dim: int, act_dim: int, learner=None):
        self.learner = learner or make_learner(self.cfg, obs_dim, act_dim)
        # demonstrations with demo_fraction 0 would never be sampled: a plain warm start then
        as_demos = self.cfg.demo_fraction > 0
        for name, into_replay in (('warm_start_bags', True), ('demonstration_bags', not as_demos)):
            bags = [b for b in self.p[name] if b]
            if bags and self.learner.on_policy:
                self.get_logger().warning(f'{name} ignored: on-policy learners use only '
                                          'their own current data')
            elif bags:
                from rl_nav_agent.bags.replay import iter_transitions
                n, bad = self.learner.demonstrate(iter_transitions(bags), into_replay)
                what = ('replay buffer warm-started with {} transitions' if into_replay
                        else 'kept {} demonstration transitions')
                self.get_logger().info(what.format(n) + f' from {bags}'
                                       + (f' ({bad} unusable ones skipped)' if bad else ''))
        if self.learner.on_policy and self.learner.version == 0:
            self._publish_new_version()   # on-policy: agents must act with version 1

    def _remove_torn_writes(self):
        """A checkpoint is written to a temporary file that is renamed only once complete:
        one still there is the torn remains of a write cut short (a killed trainer)."""
        torn = sorted(self.run_dir.glob(self.checkpoint_path.name + '.*.tmp'))
        for path in torn:
            path.unlink(missing_ok=True)
        if torn:
            self.get_logger().warning(
                f'removed {len(torn)} unfinished checkpoint write(s) ({torn[0].name}...) '
                f'left by an interrupted trainer; {self.checkpoint_path.name} is intact')

    def _resumable(self):
        """The learner restored from the run folder's checkpoint, or None: one that cannot
        be read is set aside (renamed, never deleted) and training starts afresh. A readable
        one of another configuration is a configuration error: the trainer refuses to start
        (ConfigError) and leaves the file alone."""
        try:
            state = load_checkpoint(self.checkpoint_path)
            dims = int(state['obs_dim']), int(state['act_dim'])
        except (CheckpointError, KeyError, TypeError, ValueError) as exc:
            kept = self.checkpoint_path.with_name(f'checkpoint.unreadable-{int(time.time())}.pt')
            os.replace(self.checkpoint_path, kept)
            self.get_logger().error(f'cannot resume: {exc}; kept the file as {kept.name} and '
                                    'starting from scratch')
            return None
        learner = make_learner(self.cfg, *dims)
        try:
            learner.restore(state)
        except ValueError as exc:
            raise ConfigError(
                f'{self.checkpoint_path} was written by another configuration ({exc}); '
                f"this trainer runs {self.cfg.algorithm} with hidden {list(self.cfg.hidden)}. "
                'Use another run_dir, the checkpoint\'s configuration, or resume:=false '
                '(the file is left as it is)') from None
        return learner

    def _on_raw_batch(self, data: bytes, info):
        """A batch's size is checked before it is read: deserialising a 10^5-transition
        batch only to refuse it would cost a hundred MB of Python objects."""
        if len(data) > self.p['max_batch_bytes']:
            self._note_lag(info)
            self.dropped_batches += 1
            self.complaints.warn('batch size', (
                f'dropped a TransitionBatch of {len(data)} bytes unread (more than '
                f"max_batch_bytes {self.p['max_batch_bytes']}; {self.dropped_batches} so far)"))
            return
        self._on_batch(deserialize_message(data, TransitionBatch), info)

    def _on_batch(self, msg: TransitionBatch, info):
        self._note_lag(info)
        cap = self.p['max_batch_transitions']
        if len(msg.transitions) > cap:
            self.dropped += len(msg.transitions)
            self.complaints.warn('batch size', (
                f'dropped a TransitionBatch of {len(msg.transitions)} transitions (more than '
                f'max_batch_transitions {cap})'))
            return
        self._take(msg.transitions)

    def _on_transition(self, msg: Transition, info):
        self._note_lag(info)
        self._take([msg])

    def _note_lag(self, info):
        """How long ago (wall s) the message now taken was published: the DDS source
        timestamp against this host's clock (hosts in one deployment keep NTP time)."""
        published = info.get('source_timestamp') or 0
        if published:
            self._intake_lag = (time.time_ns() - published) / 1e9
        self._taken = True

    def _take(self, transitions):
        if not transitions:
            return
        if self.learner is None:   # the first usable transition tells the dimensions
            first = next((t for t in transitions if t.observation and t.action and usable(
                len(t.observation), len(t.action), t.observation, t.action, t.reward,
                t.next_observation)), None)
            if first is None:
                self.dropped += len(transitions)
                self.complaints.warn('before the first', (
                    f'dropped {len(transitions)} unusable transition(s) from '
                    f'{transitions[-1].robot_id!r} before the first usable one (empty or '
                    'non-finite values, or observation and next observation of different '
                    'sizes)'))
                return
            self._make_learner(len(first.observation), len(first.action))
        transitions = self._same_layout(transitions)
        if not transitions:
            return
        her = getattr(self.learner, 'her', None)
        mismatches = her.mismatches if her is not None else 0
        rejected = self.learner.take(transitions)
        if her is not None and her.mismatches > mismatches:
            self.complaints.warn('her mismatch', (
                f'HER: {her.mismatches} checked transition(s) so far (the first and last '
                'of each episode) whose original goal this trainer recomputes differently '
                f'from the agent: {her.first_mismatch}; give '
                'the trainer the same task and observation parameters as the agent'))
        if rejected:
            learner = self.learner
            why = next((w for w in (why_unusable(
                learner.obs_dim, learner.act_dim, t.observation, t.action, t.reward,
                t.next_observation, t.log_prob if learner.on_policy else 0.0)
                for t in transitions) if w), 'unusable')
            t = transitions[-1]
            self.complaints.warn(kind_of('transition', why), (
                f'dropped {rejected} of {len(transitions)} transition(s) from '
                f'{t.robot_id!r} (up to seq {t.sequence}): {why}'))

    def _same_layout(self, transitions):
        """The transitions of this run's observation layout (the first one stated): data
        of another layout would train one network on two meanings of its inputs."""
        learner = self.learner
        if not learner.observation_layout:
            stated = next((t.observation_layout for t in transitions
                           if getattr(t, 'observation_layout', '')), '')
            if stated:
                learner.observation_layout = stated
                first = transitions[0]
                self.get_logger().info(f'observation layout {stated!r} (from '
                                       f'{first.publisher_id or first.robot_id!r})')
        if getattr(learner, 'her', None) is not None and layout_has_stall(
                learner.observation_layout):
            self.layout_dropped += len(transitions)
            self.complaints.warn('her stall', (
                f'dropped {len(transitions)} transition(s): HER cannot relabel observations '
                f'of layout {learner.observation_layout!r} (their stall feature depends on '
                "the episode's goal): run the agent with stall_feature:=false or the trainer "
                f'with her:=false ({self.layout_dropped} dropped so far)'))
            return []
        keep = [t for t in transitions if getattr(t, 'observation_layout', '') in (
            '', learner.observation_layout)]
        if len(keep) < len(transitions):
            bad = next(t for t in transitions if getattr(t, 'observation_layout', '') not in (
                '', learner.observation_layout))
            self.layout_dropped += len(transitions) - len(keep)
            self.complaints.warn('layout', (
                f'dropped {len(transitions) - len(keep)} transition(s) from '
                f'{bad.publisher_id or bad.robot_id!r} of observation layout '
                f'{bad.observation_layout!r}; this run learns {learner.observation_layout!r} '
                f'({self.layout_dropped} so far): that agent runs other observation '
                'parameters'))
        return keep

    def _on_result(self, msg: EpisodeResult):
        self.episodes += 1
        self.results.append((msg.outcome, msg.episode_return))

    def _train(self):
        if self.learner is None:
            return
        if not self._taken:
            self._intake_lag = 0.0          # nothing was waiting
        self._taken = False
        # Messages are taken one per subscription between ticks: a trainer starved of CPU
        # that went on updating would fall behind its inbound queue until DDS dropped
        # transitions past queue_depth. Behind by more than max_intake_lag, it takes
        # without updating until it has caught up (fewer updates per step, nothing lost).
        if 0 < self.p['max_intake_lag'] < self._intake_lag:
            self.catch_up_ticks += 1
            self.complaints.warn('intake lag', (
                f'{self._intake_lag:.1f} s behind the transitions it takes (more than '
                f"max_intake_lag {self.p['max_intake_lag']} s): updates paused until it has "
                f'caught up ({self.catch_up_ticks} ticks so far)'))
            return
        n = min(self.learner.updates_due(), self.p['max_updates_per_tick'])
        if n:
            self.learner.update(n)
            if self.learner.on_policy:
                self._publish_new_version()   # each on-policy update makes a new version
        u = self.learner.updates
        if u and u - self.last_published >= self.p['publish_every'] and \
                not self.learner.on_policy:
            self._publish_new_version()
        if u and (u - self.last_checkpoint >= self.p['checkpoint_every'] or (
                u > self.last_checkpoint and 0 < self.p['checkpoint_period']
                <= time.monotonic() - self._checkpoint_time)):
            self.save()

    def _publish_new_version(self):
        bundle = self.learner.new_policy_version()
        self.weights_pub.publish(bundle_to_msg(bundle, self.get_clock().now().to_msg(),
                                               self.trainer_id))
        self.last_published = self.learner.updates

    def save(self):
        if self.learner is None:
            return
        save_checkpoint(self.checkpoint_path, self.learner.state())
        self.last_checkpoint = self.learner.updates
        self._checkpoint_time = time.monotonic()

    # ---- statistics -------------------------------------------------------------------
    def _stats(self):
        self._check_single_trainer()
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
            now, steps = time.monotonic(), self.learner.env_steps
            if self._last_rate is not None:
                last_time, last_steps = self._last_rate
                row['env_steps_per_second'] = (steps - last_steps) / max(now - last_time, 1e-9)
            self._last_rate = (now, steps)
            self.tensorboard.write(row, steps)
        msg = TrainingStats()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.algorithm = self.cfg.algorithm
        msg.policy_version = self.learner.version
        msg.gradient_steps = self.learner.updates
        msg.env_steps = self.learner.env_steps
        msg.transitions_lost = self.learner.sequences.lost
        msg.transitions_dropped = (self.learner.rejected + self.learner.dropped + self.dropped
                                   + self.layout_dropped)
        msg.batches_dropped = self.dropped_batches
        msg.buffer_size = len(self.learner.buffer)
        msg.episodes = self.episodes
        msg.success_rate = float(row['success_rate'])
        msg.collision_rate = float(row['collision_rate'])
        msg.mean_return = float(row['mean_return'])
        msg.updates_per_second = float(self.learner.updates_per_second)
        rows = self.learner.sequences.by_publisher()
        msg.publishers = [r[0] for r in rows]
        msg.publisher_transitions = [int(r[1]) for r in rows]
        msg.publisher_lost = [int(r[2]) for r in rows]
        msg.publisher_last_seen = [float(r[3]) for r in rows]
        msg.loss_names = list(self.learner.last_stats)
        msg.loss_values = [float(v) for v in self.learner.last_stats.values()]
        self.stats_pub.publish(msg)

    def _check_single_trainer(self):
        others = self.count_publishers(self.weights_pub.topic_name) - 1
        if others > 0:
            self.complaints.warn('second trainer', (
                f'{others} other publisher(s) of policy_weights on ROS domain '
                f"{os.environ.get('ROS_DOMAIN_ID', '0')}: another trainer is running. Agents "
                f'follow the first trainer they hear (this is {self.trainer_id!r}) and refuse '
                "the others' weights; stop one, or give each its own ROS_DOMAIN_ID or "
                'namespace'))

    def close(self) -> str:
        """Checkpoint, metrics and the learning curve, then a summary line."""
        self.save()
        self.metrics.close()
        if self.tensorboard is not None:
            self.tensorboard.close()
        try:
            plot_learning_curve(self.run_dir / 'metrics.csv', self.run_dir / 'learning_curve.png')
        except Exception as exc:   # a plot must never cost the checkpoint
            self.get_logger().warning(f'learning curve not drawn: {exc}')
        if self.learner is None:
            return 'no transition received'
        learner = self.learner
        return ', '.join([f'{learner.env_steps} transitions', f'{learner.updates} updates',
                          f'policy v{learner.version}', f'{learner.sequences.lost} lost',
                          f'checkpoint {self.checkpoint_path}'])


def main(args=None):
    run(TrainerNode, 'trainer', args)


if __name__ == '__main__':
    main()
