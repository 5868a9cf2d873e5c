"""trainer_node: learns from the transitions agents publish and sends policy weights back.

  subscribes transitions (rl_nav_msgs/Transition, reliable, depth queue_depth),
             transition_batches (rl_nav_msgs/TransitionBatch, reliable, depth queue_depth),
             episode_results (rl_nav_msgs/EpisodeResult)
  publishes  policy_weights (rl_nav_msgs/PolicyWeights, reliable + transient local),
             training_stats (rl_nav_msgs/TrainingStats)
Checkpoints go to <run_dir>/checkpoint.pt (atomically); on start the trainer resumes from
it. Statistics go to <run_dir>/metrics.csv, learning_curve.png and tensorboard/. What is
admitted, when it updates, publishes and checkpoints is training/intake.py; this node
converts messages and wires timers.
"""

from __future__ import annotations

import os
import socket
import time

import torch
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from rl_nav_common.complaints import Complaints
from rl_nav_common.node_main import ConfigError, run
from rl_nav_common.qos import LATCHED, STREAM
from rl_nav_common.ros_params import declare_table
from rl_nav_msgs.msg import (EpisodeResult, PolicyWeights, TrainingStats, Transition,
                             TransitionBatch)
from rl_nav_agent.nodes.messages import bundle_to_msg, stats_msg
from rl_nav_agent.nodes.trainer_params import PARAMS, learner_config
from rl_nav_agent.training.intake import (Intake, ResumeError, intake_config, stats_row,
                                          summary, transitions_dropped)
from rl_nav_agent.training.learner import ON_POLICY
from rl_nav_agent.training.metrics import MetricsLog, plot_learning_curve
from rl_nav_agent.training.tensorboard_log import TensorBoardLog


class TrainerNode(Node):
    def __init__(self):
        super().__init__('trainer')
        values = declare_table(self, PARAMS)
        self.complaints = Complaints(self.get_logger(), values['warn_period'])
        torch.set_num_threads(int(values['torch_threads']))
        self.cfg = learner_config(values)
        if values['her'] and values['algorithm'] in ON_POLICY:
            self.get_logger().warning('her ignored: on-policy learners relabel nothing')
        self.trainer_id = socket.gethostname() + self.get_fully_qualified_name()
        self.weights_pub = self.create_publisher(PolicyWeights, 'policy_weights', LATCHED)
        self.stats_pub = self.create_publisher(TrainingStats, 'training_stats', STREAM)
        self.intake = Intake(self.cfg, intake_config(values), self.get_logger(),
                             self.complaints, self._publish)
        # Subscribed before the bags are read (seconds for 200 demonstrations): agents
        # waiting for a reader start meanwhile; what they send waits in the queue. Agents
        # send batches or single transitions; the update timer does a few updates per tick
        # so that the subscriptions are served between ticks: a learner slower than the
        # agents lags behind (fewer updates per step) rather than letting DDS drop them.
        inbound = QoSProfile(depth=values['queue_depth'],
                             reliability=ReliabilityPolicy.RELIABLE)
        self.create_subscription(Transition, 'transitions', self._on_transition, inbound)
        self.create_subscription(TransitionBatch, 'transition_batches', self._on_raw_batch,
                                 inbound, raw=True)
        self.create_subscription(EpisodeResult, 'episode_results', self._on_result, STREAM)
        steady = Clock(clock_type=ClockType.STEADY_TIME)    # housekeeping: wall time
        self.create_timer(0.002, self.intake.tick, clock=steady)
        self.create_timer(values['stats_period'], self._stats, clock=steady)
        try:
            started = self.intake.start()     # the checkpoint is checked before any write
        except ResumeError as exc:
            raise ConfigError(str(exc)) from None
        run_dir = self.intake.run_dir
        self.metrics = MetricsLog(run_dir / 'metrics.csv')
        self.tensorboard = None
        if values['tensorboard']:
            try:   # set-up installs tensorboard; an apt install may lack it
                self.tensorboard = TensorBoardLog(run_dir / 'tensorboard', '.trainer')
            except ImportError as exc:
                self.get_logger().warning(f'tensorboard not usable ({exc}): CSV and PNG only')
        self._started = time.monotonic()
        self._last_rate = None       # (monotonic s, env steps) of the last statistics row
        self.get_logger().info(f'{self.cfg.algorithm} trainer, run folder {run_dir}, '
                               f'{started}')

    def _publish(self, bundle):
        self.weights_pub.publish(bundle_to_msg(bundle, self.get_clock().now().to_msg(),
                                               self.trainer_id))

    # ---- messages in ------------------------------------------------------------------
    def _on_raw_batch(self, data: bytes, info):
        """A batch's size is checked before it is read: deserialising a 10^5-transition
        batch only to refuse it would cost a hundred MB of Python objects."""
        if self.intake.refuse_size(len(data)):
            return
        msg = deserialize_message(data, TransitionBatch)
        self.intake.take_batch(msg.transitions, info.get('source_timestamp') or 0)

    def _on_transition(self, msg: Transition, info):
        self.intake.note_lag(info.get('source_timestamp') or 0)
        self.intake.take([msg])

    def _on_result(self, msg: EpisodeResult):
        self.intake.result(msg.outcome, msg.episode_return)

    # ---- statistics -------------------------------------------------------------------
    def _stats(self):
        self._check_single_trainer()
        if self.intake.learner is None:
            return
        row = stats_row(self.intake, time.monotonic() - self._started)
        self.metrics.write(row)
        if self.tensorboard is not None:
            now, steps = time.monotonic(), row['env_steps']
            if self._last_rate is not None:
                last_time, last_steps = self._last_rate
                row['env_steps_per_second'] = (steps - last_steps) / max(now - last_time, 1e-9)
            self._last_rate = (now, steps)
            self.tensorboard.write(row, steps)
        self.stats_pub.publish(stats_msg(self.intake, row, self.get_clock().now().to_msg(),
                                         transitions_dropped(self.intake)))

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
        self.intake.save()
        self.metrics.close()
        if self.tensorboard is not None:
            self.tensorboard.close()
        try:
            plot_learning_curve(self.intake.run_dir / 'metrics.csv',
                                self.intake.run_dir / 'learning_curve.png')
        except Exception as exc:   # a plot must never cost the checkpoint
            self.get_logger().warning(f'learning curve not drawn: {exc}')
        return summary(self.intake)


def main(args=None):
    run(TrainerNode, 'trainer', args)


if __name__ == '__main__':
    main()
