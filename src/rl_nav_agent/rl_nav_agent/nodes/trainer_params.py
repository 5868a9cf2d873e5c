"""trainer_node's parameters (config/trainer.yaml must carry exactly these defaults)."""

from __future__ import annotations

import dataclasses

from rl_nav_common.param_table import Param
from rl_nav_agent.training.learner import ALGORITHMS, LearnerConfig

PARAMS = [
    Param('algorithm', 'sac', 'Learning algorithm: sac, td3, ddpg (off-policy, replay '
          'buffer) or ppo, a2c, reinforce, trpo, qprop (on-policy, current policy version '
          'only; qprop also trains an off-policy critic on every transition)',
          choices=ALGORITHMS),
    Param('run_dir', 'runs/default', 'Folder for checkpoint.pt, metrics.csv, '
          'learning_curve.png'),
    Param('resume', True, 'Resume from <run_dir>/checkpoint.pt when it exists'),
    Param('seed', 0, 'Seed of network initialisation and replay sampling'),
    Param('buffer_size', 300_000, 'Replay buffer capacity, transitions', low=1),
    Param('learning_starts', 2_000, 'Transitions received before the first update', low=0),
    Param('updates_per_step', 1.0, 'Gradient updates per received transition (UTD ratio)',
          low=0.0),
    Param('batch_size', 256, 'Minibatch size', low=1),
    Param('hidden', [256, 256], 'Hidden layer widths of actor and critics', low=1),
    Param('gamma', 0.99, 'Discount factor', low=0.0, high=1.0),
    Param('n_step', 5, 'Off-policy: rewards summed into each stored transition (n-step '
          'returns; 1 = one-step TD)', low=1, high=100),
    Param('tau', 0.005, 'Polyak averaging factor of target networks', low=0.0, high=1.0),
    Param('learning_rate', 3e-4, "Adam learning rate of every network (actor, critics, SAC's "
          "temperature; Q-Prop's off-policy critic keeps 1e-3)", low=0.0),
    Param('n_steps', 2048, 'On-policy: transitions per update (all robots together)', low=1),
    Param('epochs', 10, 'PPO: passes over each rollout', low=1),
    Param('minibatch_size', 64, 'PPO: minibatch size', low=1),
    Param('max_kl', 0.01, 'TRPO, Q-Prop: trust region, the largest mean KL divergence of '
          'one policy step (nats)', low=0.0),
    Param('qprop_eta', 'conservative', "Q-Prop: use the critic's control variate when it "
          "correlates with the advantages ('conservative') or with its sign either way "
          "('aggressive')", choices=('conservative', 'aggressive')),
    Param('q_updates', 500, 'Q-Prop: critic minibatch updates (batch_size, from a '
          'buffer_size replay buffer) before each policy step', low=0),
    Param('her', False, 'Off-policy: hindsight experience replay (future strategy, 4 '
          'relabelled goals per transition); needs '
          'transitions that carry pose, next_pose, goal and the observation and reward '
          'layouts they were made with (agent_node sends them)'),
    Param('normalize_observations', False, 'Off-policy: learn from observations scaled by '
          'their running mean and variance (updated with every transition taken, applied '
          'when a minibatch is drawn, published with the weights so agents scale alike; '
          "stable-baselines3's VecNormalize); goal-reaching arms need it, navigation's "
          'bounded observation does not'),
    Param('publish_every', 200, 'Publish policy weights every this many updates', low=1),
    Param('checkpoint_every', 2_000, 'Write a checkpoint every this many updates', low=1),
    Param('checkpoint_period', 60.0, 'Also write one when this many seconds (wall) have '
          'passed since the last and there was an update since (on-policy learners update '
          'rarely); 0 = by updates only', low=0.0),
    Param('stats_period', 2.0, 'Seconds (wall) between training statistics', low=0.01),
    Param('max_intake_lag', 5.0, 'When the messages taken were published more than this '
          'long ago (wall s, from the DDS source timestamp: no simulator clock needed, so '
          'it holds for actors on other hosts) the trainer stops updating until it has '
          'caught up with its inbound queue: short of CPU it learns less per step instead '
          'of losing transitions past queue_depth; 0 = never pause', low=0.0),
    Param('warm_start_bags', [''], 'Recordings (bags or folders of splits) whose transitions '
          "pre-fill the replay buffer of an off-policy learner ([''] = none)"),
    Param('demonstration_bags', [''], 'Recordings of expert demonstrations (rl_nav_tools '
          'demonstrations): an off-policy learner keeps them in a buffer of their own, draws '
          "demo_fraction of every minibatch from it and clones them ([''] = none)"),
    Param('demo_fraction', 0.5, 'Share of each minibatch drawn from the demonstrations',
          low=0.0, high=1.0),
    Param('torch_threads', 1, 'torch intra-op threads', low=1),
    Param('warn_period', 5.0, 'Seconds between warnings of one kind about bad input (the '
          'others are counted and the count logged with the next)', low=0.0),
    Param('queue_depth', 1000, 'Inbound queue: transition messages that may wait for the '
          "trainer (the subscriptions' history depth); a reliable publisher is held back "
          'beyond it', low=1),
    Param('tensorboard', True, 'Also log the statistics to <run_dir>/tensorboard as '
          'TensorBoard scalars (losses/, charts/; tensorboard --logdir runs)'),
]


def learner_config(p: dict) -> LearnerConfig:
    """The LearnerConfig of these parameter values: every field from the parameter of its
    name."""
    named = {f.name: p[f.name] for f in dataclasses.fields(LearnerConfig) if f.name in p}
    return LearnerConfig(**{**named, 'hidden': tuple(p['hidden'])})
