"""Hindsight experience replay for navigation (Andrychowicz et al. 2017), 'future' strategy.

Each transition carries the robot's pose before and after the step and the episode's goal,
all in the odometry frame (rl_nav_msgs/Transition pose, next_pose, goal), and the layouts of
its observation and reward (observation_layout, reward_layout): the relabeller recomputes
with the sending agent's own configuration, so the trainer copies none of it. When an episode
ends, every one of its transitions is stored again `k` times, each toward a goal the robot
actually reached later in the same episode (the position after a step t' >= t, drawn
uniformly). For such a goal the goal part of both observations (observation.py's
goal_features) and the reward (task.py's evaluate_step, dense or sparse) are recomputed; a
relabelled transition terminates when it reaches its goal, and a collision stays a
collision, terminal, whatever the goal. A truncated step is not truncated for a relabelled
goal (the agent's time limit is not part of the relabelled task).

A drawn goal that lies within goal_tolerance of where the step starts gives no copy (counted
in `already_reached`): the agent never sees such a state, since its episode ends when it
reaches its goal, and any action there is rewarded as reaching it. A slow robot's future
positions mostly lie that close; kept, such copies made up to 61 % of the replay buffer
with the +10 goal reward, and TD3 learned to stop and turn on the spot everywhere (0 %
success, 0 % collisions: docs/EXPERIMENTS.md). A goal environment whose episodes do not end
at the goal (FetchReach) keeps every copy.

The recomputation is checked on the original goal, at the first and the last step of each
episode (the last is where goal reward and collision penalty show): the goal features and
the reward it gives must equal what the agent sent, else the layouts do not describe what
the agent computed (`mismatches` counts the checked steps that differ, `first_mismatch`
describes the first).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.core.observation import ObservationConfig, goal_features, parse_layout, \
    with_goal
from rl_nav_agent.core.task import TaskConfig, evaluate_step, parse_reward_layout


@dataclass
class HerStep:
    obs: np.ndarray
    act: np.ndarray
    reward: float
    next_obs: np.ndarray
    terminated: bool
    pose: tuple
    next_pose: tuple
    goal: tuple
    obs_cfg: ObservationConfig      # the sending agent's (from its observation_layout)
    task: TaskConfig                # the sending agent's reward (from its reward_layout)


def distance(pose, goal) -> float:
    return math.hypot(goal[0] - pose[0], goal[1] - pose[1])


def collided(step: HerStep) -> bool:
    """A terminated step that did not reach its goal ended by a collision."""
    return step.terminated and distance(step.next_pose, step.goal) > step.task.goal_tolerance


def relabel(step: HerStep, goal):
    """(obs, next_obs, reward, terminated) of step toward goal."""
    out = evaluate_step(step.task, distance(step.pose, goal), distance(step.next_pose, goal),
                        collided(step), steps=0)
    return (with_goal(step.obs, step.pose, goal, step.obs_cfg),
            with_goal(step.next_obs, step.next_pose, goal, step.obs_cfg), out.reward,
            out.terminated)


def agrees(step: HerStep) -> str | None:
    """None if the original goal's recomputation gives what the agent sent, else what
    differs."""
    cfg = step.obs_cfg
    features = np.asarray(goal_features(step.pose, step.goal, cfg), np.float32)
    sent = np.asarray(step.obs[cfg.sectors:cfg.sectors + 3], np.float32)
    if sent.shape != features.shape or not np.allclose(sent, features, atol=1e-4):
        return (f'goal features {np.round(sent, 4).tolist()} sent, '
                f'{np.round(features, 4).tolist()} recomputed with observation layout '
                f'{cfg.layout!r}')
    _, _, reward, _ = relabel(step, step.goal)
    if not math.isclose(reward, step.reward, abs_tol=1e-3):
        return (f'reward {step.reward:.4f} sent, {reward:.4f} recomputed with reward layout '
                f'{step.task.reward_layout!r}')
    return None


@functools.lru_cache(maxsize=64)
def configs(observation_layout: str, reward_layout: str):
    """(ObservationConfig, TaskConfig) of a transition's layouts; ValueError naming the one
    that is empty or not a layout."""
    if not observation_layout or not reward_layout:
        raise ValueError('no ' + ('observation_layout' if not observation_layout
                                  else 'reward_layout'))
    return parse_layout(observation_layout), parse_reward_layout(reward_layout)


class NavigationGoals:
    """What HER relabels with in navigation: a transition's hindsight record is (episode id,
    pose, next pose, goal, observation layout, reward layout) as rl_nav_msgs/Transition
    carries it; the goal a relabelled copy aims at is the position a later step reached."""

    def step(self, arrays, reward: float, terminated: bool, record):
        """(episode id, HerStep) of a transition; None when its poses or goal are unusable
        (nothing to relabel with); ValueError naming a missing or bad layout."""
        episode_id, pose, next_pose, goal, observation_layout, reward_layout = record
        pose, next_pose, goal = (np.asarray(v, np.float64) for v in (pose, next_pose, goal))
        if not (pose.shape == next_pose.shape == (3,) and goal.shape == (2,)
                and np.all(np.isfinite(pose)) and np.all(np.isfinite(next_pose))
                and np.all(np.isfinite(goal))):
            return None
        obs_cfg, task = configs(str(observation_layout), str(reward_layout))
        obs, act, next_obs = arrays
        return int(episode_id), HerStep(obs, act, reward, next_obs, terminated, tuple(pose),
                                        tuple(next_pose), tuple(goal), obs_cfg, task)

    @staticmethod
    def relabel(step: HerStep, future: HerStep):
        """(obs, act, reward, next_obs, terminated) of step toward where `future` ended."""
        obs, nxt, reward, terminated = relabel(step, future.next_pose[:2])
        return obs, step.act, reward, nxt, terminated

    check = staticmethod(agrees)

    @staticmethod
    def already_reached(step: HerStep, future: HerStep) -> bool:
        """Whether where `future` ended lies within the goal tolerance of the step's start:
        a state the task never shows (no copy)."""
        return distance(step.pose, future.next_pose) <= step.task.goal_tolerance


class HindsightRelabeller:
    """Collects each publisher's current episode; returns its relabelled transitions when
    it ends (a terminated or truncated step, or a step of a newer episode). `goals` is what
    a transition's hindsight record means and how a copy is relabelled (NavigationGoals, or
    rl_nav_tools/learning/goal_task.py's for a gymnasium goal environment): its step(),
    relabel(step, future), check(step) (None, or what the original goal's recomputation
    finds different from what was sent) and already_reached(step, future) (True: no copy
    toward that goal)."""

    def __init__(self, k: int, seed: int = 0, max_episode_steps: int = 10_000, goals=None):
        self.k = k
        self.goals = NavigationGoals() if goals is None else goals
        self.rng = np.random.default_rng([seed, 7])
        self.max_episode_steps = max_episode_steps
        self.open = {}                  # publisher -> (episode id, [steps])
        self.mismatches = 0
        self.first_mismatch = None
        self.relabelled = 0
        self.already_reached = 0        # drawn goals that gave no copy (already_reached)
        self.unlabelled = 0             # transitions without usable layouts: kept, not relabelled
        self.first_unlabelled = None    # why, for the first of them

    def take(self, publisher: str, arrays, reward: float, terminated: bool, ends: bool,
             record) -> list[tuple]:
        """add() a transition by its hindsight record (goals.step makes the step)."""
        try:
            made = self.goals.step(arrays, reward, terminated, record)
        except ValueError as exc:       # a bag from before reward_layout, or a bad one
            self.unlabelled += 1
            self.first_unlabelled = self.first_unlabelled or str(exc)
            return []
        if made is None:
            return []                   # nothing to relabel with: the original only
        return self.add(publisher, made[0], made[1], ends)

    def add(self, publisher: str, episode_id: int, step, ends: bool) -> list[tuple]:
        """Relabelled (obs, act, reward, next_obs, terminated) tuples, [] until an episode
        of this publisher ends."""
        out = []
        current = self.open.get(publisher)
        if current is not None and current[0] != episode_id:   # its end never came
            out += self.relabel_episode(current[1])
            current = None
        if current is None:
            current = self.open[publisher] = (episode_id, [])
        if ends or not current[1]:
            self.check(step)
        current[1].append(step)
        if ends or len(current[1]) >= self.max_episode_steps:
            out += self.relabel_episode(self.open.pop(publisher)[1])
        return out

    def check(self, step):
        why = self.goals.check(step)
        if why is not None:
            self.mismatches += 1
            self.first_mismatch = self.first_mismatch or why

    def relabel_episode(self, steps: list) -> list[tuple]:
        n, out = len(steps), []
        for t, step in enumerate(steps):
            for future in self.rng.integers(t, n, size=self.k):
                if self.goals.already_reached(step, steps[future]):
                    self.already_reached += 1
                else:
                    out.append(self.goals.relabel(step, steps[future]))
        self.relabelled += len(out)
        return out
