"""Training and evaluating a learner on the navigation task in one process (nav_task.py):
the trainer's own learner, the agent's own policy and task code, no topics. For learning
tests, sample-efficiency studies and benchmarks; wall-clock figures come from make demo.
"""

from __future__ import annotations

import copy
import time

import numpy as np
import torch

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.task import TaskConfig
from rl_nav_agent.training.learner import ON_POLICY, LearnerConfig, make_learner
from rl_nav_common.episodes import eval_seeds
from rl_nav_tools.learning.collisions import KINDS
from rl_nav_tools.learning.nav_task import NavTask

PUBLISH_EVERY = 200     # env steps between policy versions, as the trainer publishes


def evaluate(policy: Policy, episodes: int, obs_cfg: ObservationConfig = ObservationConfig(),
             world: str = 'random_obstacles', task_cfg: TaskConfig = TaskConfig(),
             deterministic: bool = True, seeds=None, keep_failure: bool = False,
             **task) -> dict:
    """Success and collision rates of the policy (its mean action, or with deterministic
    False its sampled actions, seeded) on the first `episodes` held-out seeds (or on
    `seeds`, e.g. rl_nav_common.episodes.validation_seeds). task: NavTask's other options
    (plan_lookahead, perturbation, core, robot, lidar). A goal is reached when the robot
    judges it so, by its odometry, as on a robot; with a perturbation, goal_error_m is the
    mean true distance from the goal where it did (drifting odometry puts it elsewhere).
    collision_kinds: how many collisions of each kind (collisions.py); commands_changed:
    the share of steps whose command evasion or the shield changed; plan_steered: the share
    of observations that showed the policy a plan's steering point (plan_lookahead > 0)
    instead of the goal. keep_failure: also
    first_failure, the first episode that did not reach its goal ({'seed', 'outcome',
    'poses', 'goal'}; None if all did), for a picture of it."""
    env = NavTask(world, seed=12345, obs_cfg=obs_cfg, task_cfg=task_cfg, **task)
    if not deterministic:     # its own sampler: evaluating leaves training's draws alone
        policy = copy.copy(policy)
        policy.generator = torch.Generator().manual_seed(12345)
    counts = {outcomes.GOAL: 0, outcomes.COLLISION: 0, outcomes.TIMEOUT: 0}
    chosen = eval_seeds(episodes) if seeds is None else list(seeds)[:episodes]
    if not chosen:
        raise ValueError('evaluate: no episodes to run')
    errors, kinds, failure = [], dict.fromkeys(KINDS, 0), None
    for seed in chosen:
        obs, done = env.reset(seed), False
        while not done:
            action = policy.act(obs, deterministic=deterministic)[0]
            obs, _, term, trunc, outcome = env.step(action)
            done = term or trunc
        if outcome == outcomes.GOAL:
            errors.append(env.true_goal_distance())
        elif outcome == outcomes.COLLISION:
            kinds[env.collision_kind()] += 1
        if outcome != outcomes.GOAL and failure is None:
            failure = {'seed': int(seed), 'outcome': outcomes.name(outcome),
                       'poses': list(env.poses), 'goal': tuple(env.episodes[0].goal)}
        counts[outcome] += 1
    result = {'success': counts[outcomes.GOAL] / len(chosen),
              'collision': counts[outcomes.COLLISION] / len(chosen),
              'collision_kinds': kinds,
              'commands_changed': round(env.changed / max(env.steps, 1), 4),
              'plan_steered': round(env.planned / max(env.observed, 1), 4)}
    if keep_failure:
        result['first_failure'] = failure
    if env.perturber is not None:
        result['goal_error_m'] = round(float(np.mean(errors)), 4) if errors else None
    return result


def _evaluation_point(policy: Policy, step: int, learner, t0: float, eval_episodes: int,
                      env, stochastic_eval: bool, probe=None) -> dict:
    point = {'steps': step, 'updates': learner.updates,
             'wall_s': round(time.monotonic() - t0, 1), **env.evaluate(policy, eval_episodes)}
    if probe is not None:
        point.update(probe(learner, policy))
    if stochastic_eval:
        sampled = evaluate(policy, eval_episodes, env.obs_cfg, env.world, env.task_cfg,
                           deterministic=False)
        point.update({'stochastic_' + k: v for k, v in sampled.items()})
    return point


def learn(learner, policy: Policy, step: int, on_policy: bool,
          publish_every: int = PUBLISH_EVERY, publish: bool = False):
    """The learner's side of one environment step in the in-process loops (train() and
    benchmarks/bench_learn.py): what trainer_node does between its topics. Off-policy
    learners update as transitions come (updates_per_step) and the policy takes a new
    version every publish_every steps (and now, with publish); on-policy ones update once a
    rollout of the current version is full, and the policy takes each new version at once
    (the version protocol)."""
    if on_policy:
        if learner.updates_due():
            learner.update(1)
            policy.load(learner.new_policy_version())
    else:
        learner.update(learner.updates_due())
        if publish or (step % publish_every == 0 and learner.updates):
            policy.load(learner.new_policy_version())


def train(cfg: LearnerConfig, steps: int, obs_cfg: ObservationConfig = ObservationConfig(),
          seed: int = 0, on_point=None, eval_every: int = 0, eval_episodes: int = 50,
          world: str = 'random_obstacles', noise: float = 0.1, demonstrations=(),
          task_cfg: TaskConfig = TaskConfig(), stochastic_eval: bool = False, env=None,
          publish_every: int = PUBLISH_EVERY, probe=None):
    """Train a learner for `steps` environment steps; returns (policy, curve), curve the
    evaluations every eval_every steps and at the end (on_point(point) each).
    The loop is agent_node's and trainer_node's without the topics: Policy.step acts
    (with `noise` for TD3 and DDPG), the learner spine takes the transitions, learn()
    updates (an off-policy policy also takes the latest version before each evaluation).
    env: the task, NavTask(world, seed, obs_cfg, task_cfg) unless given another with the
    same interface (obs_dim, act_dim, reset(), step(action) -> (obs, reward, terminated,
    truncated, outcome), hindsight_record(), evaluate(policy, episodes) -> rates, and
    `goals` for HER if its records are not navigation's: goal_task.py's GoalTask).
    demonstrations: Transition-like records given to an off-policy learner first
    (demo_fraction > 0: as demonstrations, else into the replay buffer). stochastic_eval:
    each point also has the sampled policy's rates (stochastic_success,
    stochastic_collision; navigation only). probe(learner, policy) -> dict: more figures
    for each point, e.g. the critic's estimate against the returns it estimates
    (benchmarks/fetch_reach.py)."""
    on_policy, demonstrations = cfg.algorithm in ON_POLICY, list(demonstrations)
    if on_policy and demonstrations:
        raise ValueError(f'train: demonstrations need an off-policy learner, not '
                         f'{cfg.algorithm}')
    if env is None:
        env = NavTask(world, seed=seed, obs_cfg=obs_cfg, task_cfg=task_cfg)
    learner = make_learner(cfg, env.obs_dim, env.act_dim, getattr(env, 'goals', None))
    if demonstrations:
        learner.demonstrate(demonstrations, into_replay=cfg.demo_fraction <= 0)
    policy = Policy(env.obs_dim, env.act_dim, seed=seed)
    if on_policy:
        policy.load(learner.new_policy_version())
    rng = np.random.default_rng([seed, 3])
    obs, t0, curve = env.reset(), time.monotonic(), []
    for step in range(1, steps + 1):
        actions, logps, raws = policy.step(obs[None], True, noise, rng)
        nxt, reward, term, trunc, _ = env.step(actions[0])
        learner.add('robot', step, obs, raws[0], reward, nxt, term, trunc, policy.version,
                    float(logps[0]), env.hindsight_record() if cfg.her else None)
        obs = env.reset() if (term or trunc) else nxt
        evaluating = (eval_every and step % eval_every == 0) or step == steps
        learn(learner, policy, step, on_policy, publish_every, publish=evaluating)
        if evaluating:
            point = _evaluation_point(policy, step, learner, t0, eval_episodes, env,
                                      stochastic_eval, probe)
            curve.append(point)
            if on_point:
                on_point(point)
    return policy, curve
