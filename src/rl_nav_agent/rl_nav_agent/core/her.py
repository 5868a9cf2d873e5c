"""Hindsight experience replay for navigation (Andrychowicz et al. 2017), 'future' strategy.

Each transition carries the robot's pose before and after the step and the episode's goal,
all in the odometry frame (rl_nav_msgs/Transition pose, next_pose, goal). When an episode
ends, every one of its transitions is stored again `k` times, each toward a goal the robot
actually reached later in the same episode (the position after a step t' >= t, drawn
uniformly). For such a goal the goal part of both observations (observation.py's
goal_features) and the reward (task.py's evaluate_step, dense or sparse) are recomputed; a
relabelled transition terminates when it reaches its goal, and a collision stays a
collision, terminal, whatever the goal. A truncated step is not truncated for a relabelled
goal (the agent's time limit is not part of the relabelled task).

The recomputation is checked on the original goal, at the first and the last step of each
episode (the last is where goal reward and collision penalty show): the goal features and
the reward it gives must equal what the agent sent, else the relabeller's task or
observation parameters differ from the agent's (`mismatches` counts the checked steps that
differ, `first_mismatch` describes the first).
Proximity penalties are not recomputed (they need the clearance): with one the check fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.core.observation import ObservationConfig, goal_features, with_goal
from rl_nav_agent.core.task import TaskConfig, evaluate_step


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


def distance(pose, goal) -> float:
    return math.hypot(goal[0] - pose[0], goal[1] - pose[1])


def collided(step: HerStep, task: TaskConfig) -> bool:
    """A terminated step that did not reach its goal ended by a collision."""
    return step.terminated and distance(step.next_pose, step.goal) > task.goal_tolerance


def relabel(step: HerStep, goal, task: TaskConfig, obs_cfg: ObservationConfig):
    """(obs, next_obs, reward, terminated) of step toward goal."""
    out = evaluate_step(task, distance(step.pose, goal), distance(step.next_pose, goal),
                        collided(step, task), steps=0)
    return (with_goal(step.obs, step.pose, goal, obs_cfg),
            with_goal(step.next_obs, step.next_pose, goal, obs_cfg), out.reward,
            out.terminated)


def agrees(step: HerStep, task: TaskConfig, obs_cfg: ObservationConfig) -> str | None:
    """None if the original goal's recomputation gives what the agent sent, else what
    differs."""
    features = np.asarray(goal_features(step.pose, step.goal, obs_cfg), np.float32)
    sent = np.asarray(step.obs[obs_cfg.sectors:obs_cfg.sectors + 3], np.float32)
    if sent.shape != features.shape or not np.allclose(sent, features, atol=1e-4):
        return (f'goal features {np.round(sent, 4).tolist()} sent, '
                f'{np.round(features, 4).tolist()} recomputed (sectors, max_goal_distance?)')
    _, _, reward, _ = relabel(step, step.goal, task, obs_cfg)
    if not math.isclose(reward, step.reward, abs_tol=1e-3):
        return (f'reward {step.reward:.4f} sent, {reward:.4f} recomputed (goal_tolerance, '
                'progress_weight, goal_reward, collision_penalty, step_cost, reward, '
                'proximity_penalty?)')
    return None


class HindsightRelabeller:
    """Collects each publisher's current episode; returns its relabelled transitions when
    it ends (a terminated or truncated step, or a step of a newer episode)."""

    def __init__(self, k: int, task: TaskConfig, obs_cfg: ObservationConfig, seed: int = 0,
                 max_episode_steps: int = 10_000):
        self.k, self.task, self.obs_cfg = k, task, obs_cfg
        self.rng = np.random.default_rng([seed, 7])
        self.max_episode_steps = max_episode_steps
        self.open = {}                  # publisher -> (episode id, [HerStep])
        self.mismatches = 0
        self.first_mismatch = None
        self.relabelled = 0

    def add(self, publisher: str, episode_id: int, step: HerStep,
            ends: bool) -> list[tuple]:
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

    def check(self, step: HerStep):
        why = agrees(step, self.task, self.obs_cfg)
        if why is not None:
            self.mismatches += 1
            self.first_mismatch = self.first_mismatch or why

    def relabel_episode(self, steps: list[HerStep]) -> list[tuple]:
        n, out = len(steps), []
        for t, step in enumerate(steps):
            for future in self.rng.integers(t, n, size=self.k):
                obs, nxt, reward, terminated = relabel(step, steps[future].next_pose[:2],
                                                       self.task, self.obs_cfg)
                out.append((obs, step.act, reward, nxt, terminated))
        self.relabelled += len(out)
        return out
