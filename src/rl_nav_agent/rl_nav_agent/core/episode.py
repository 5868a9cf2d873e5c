"""One robot's episode bookkeeping in the agent: observation -> transition -> outcome.

Pure: the agent node feeds it synchronised (scan, odom, contact) steps and publishes what
it returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.core.motion import closing_speeds, lateral_of, track
from rl_nav_agent.core.observation import ObservationConfig, build_observation, scan_sectors
from rl_nav_agent.core.passages import passage_sectors
from rl_nav_agent.core.rotation_shim import nearest_return, turn_direction
from rl_nav_agent.core.task import StepOutcome, TaskConfig, evaluate_step
from rl_nav_agent.core.trail import trail_features


# closing speeds over this many steps (0.2 s at the 0.1 s step): half the range noise of one
MOTION_STEPS = 2


@dataclass
class Transition:
    episode_id: int
    step: int
    observation: np.ndarray
    action: np.ndarray
    reward: float
    next_observation: np.ndarray
    terminated: bool
    truncated: bool
    policy_version: int
    log_prob: float
    value: float
    pose: tuple = (0.0, 0.0, 0.0)          # x, y, yaw at observation (odometry frame)
    next_pose: tuple = (0.0, 0.0, 0.0)     # ... at next_observation
    goal: tuple = (0.0, 0.0)               # the episode's goal x, y


@dataclass
class EpisodeSummary:
    episode_id: int
    outcome: int
    steps: int
    episode_return: float
    path_length: float
    start_goal_distance: float
    duration_ns: int
    policy_version: int


class Episode:
    """Tracks the current episode of one robot."""

    def __init__(self, obs_cfg: ObservationConfig, task_cfg: TaskConfig, act_dim: int = 2):
        self.obs_cfg, self.task_cfg, self.act_dim = obs_cfg, task_cfg, act_dim
        self.active = False
        self.episode_id = -1
        self.potential = None
        self.tracked = self.scan = None
        self.turn = 0

    def start(self, episode_id: int, goal, stamp_ns: int | None):
        """stamp_ns: sim time the episode starts at; None = at its first observation."""
        self.episode_id = episode_id
        self.goal = (float(goal[0]), float(goal[1]))
        self.start_ns = stamp_ns
        self.active = True
        self.steps = 0
        self.ret = 0.0
        self.path = 0.0
        self.last_pose = None
        self.start_distance = None
        self.prev = None            # (obs, action, log_prob, value, version, distance, pose,
        #                             last_path) of the step awaiting its outcome
        self.last_action = np.zeros(self.act_dim, np.float32)
        self.seen = []              # (scan, pose, stamp_ns) of the last steps (motion_scale,
        #                             evasion_horizon)
        self.tracked = None         # the last scan's tracked objects (motion.track) and
        self.scan = None            # that scan, for evasion (core/evasion.py)
        self.trail = []             # (x, y) of every observation so far (trail_radius)
        self.turn = 0               # turning in place towards the plan: -1, 0, +1
        #                             (rotate_to_plan, core/rotation_shim.py)
        self.potential = None       # xy -> path length to the goal, m (progress 'path')
        self.last_path = None       # (the potential, its value) at the last observation

    def use_path(self, potential):
        """progress 'path': the episode's path lengths to its goal from here on come from
        potential (xy -> m, inf where it knows none; e.g. a GridPlanner's path_distance),
        None: none known (the straight distance counts)."""
        self.potential = potential

    def observe(self, scan, pose, stamp_ns: int, steer=None) -> tuple[np.ndarray, float]:
        """Observation vector and goal distance for a synchronised step. steer: the point
        the policy is shown as its goal (a subgoal along a plan); the episode's goal
        otherwise. Rewards and outcomes are the episode goal's. With the task's
        footprint_margin the policy sees every range that much shorter: a robot larger
        than the one it was trained for, among obstacles grown by the difference."""
        if self.task_cfg.footprint_margin > 0:
            scan = {**scan, 'ranges': np.asarray(scan['ranges'], np.float64)
                    - self.task_cfg.footprint_margin}     # NaN, +-inf stay as they are
        sectors = scan_sectors(scan['ranges'], scan['angle_min'], scan['angle_increment'],
                               scan['range_min'], scan['range_max'], self.obs_cfg)
        distance = math.hypot(self.goal[0] - pose[0], self.goal[1] - pose[1])
        c = self.obs_cfg
        passages = passage_sectors(
            scan['ranges'], scan['angle_min'], scan['angle_increment'], scan['range_min'],
            scan['range_max'], c.sectors, c.fov, c.max_range, c.passage_radius,
        ) if c.passage_radius > 0 else None
        motion = None
        evading = self.task_cfg.evasion_horizon > 0
        if c.motion_scale > 0 or evading:   # against the scan MOTION_STEPS back (or the oldest)
            motion = np.zeros(2 * c.sectors) if c.motion_scale > 0 else None
            self.tracked = None
            if self.seen:
                then, at = self.seen[0][0], self.seen[0][1]
                dt = (stamp_ns - self.seen[0][2]) * 1e-9
                self.tracked = track(scan, then, at, pose, dt)
                if motion is not None:
                    motion[:c.sectors] = closing_speeds(scan, then, at, pose, dt, c.sectors,
                                                        c.fov, c.max_range, c.motion_scale)
                    motion[c.sectors:] = lateral_of(scan, self.tracked, c.sectors, c.fov,
                                                    c.motion_scale)
            self.scan = scan
            self.seen = (self.seen + [(scan, pose, stamp_ns)])[-MOTION_STEPS:]
        trail = None
        if c.trail_radius > 0:
            trail = trail_features(self.trail, pose, c.trail_radius)
            self.trail.append((float(pose[0]), float(pose[1])))
        if self.task_cfg.rotate_to_plan > 0:
            self.turn = turn_direction(pose, steer, self.task_cfg.rotate_to_plan, self.turn,
                                       nearest_return(scan))
        obs = build_observation(sectors, pose, self.goal if steer is None else steer,
                                self.last_action, c, motion, passages, trail)
        if self.task_cfg.progress == 'path' and self.potential is not None:
            self.last_path = (self.potential, float(self.potential(pose[:2])))
        else:
            self.last_path = None
        if self.last_pose is not None:
            self.path += math.hypot(pose[0] - self.last_pose[0], pose[1] - self.last_pose[1])
        else:
            self.start_distance = distance
            if self.start_ns is None:
                self.start_ns = stamp_ns
        self.last_pose = pose
        return obs, distance

    def close_step(self, obs, distance, in_contact: bool) -> tuple[Transition, StepOutcome] | None:
        """The transition ending at this observation (None on the episode's first)."""
        if self.prev is None:
            return None
        p_obs, p_act, p_logp, p_value, p_version, p_distance, p_pose, p_path = self.prev
        self.steps += 1
        progress = None         # along the path where one potential knows both ends
        if p_path is not None and self.last_path is not None and \
                p_path[0] is self.last_path[0] and \
                math.isfinite(p_path[1]) and math.isfinite(self.last_path[1]):
            progress = p_path[1] - self.last_path[1]
        out = evaluate_step(self.task_cfg, p_distance, distance, in_contact, self.steps,
                            progress)
        self.ret += out.reward
        tr = Transition(self.episode_id, self.steps - 1, p_obs, p_act, out.reward, obs,
                        out.terminated, out.truncated, p_version, p_logp, p_value,
                        tuple(p_pose), tuple(self.last_pose), self.goal)
        return tr, out

    def act(self, obs, distance, action, log_prob, value, version):
        self.prev = (obs, np.asarray(action, np.float32), log_prob, value, version, distance,
                     self.last_pose, self.last_path)
        self.last_action = np.clip(np.asarray(action, np.float32), -1.0, 1.0)

    def finish(self, outcome: int, stamp_ns: int, version: int) -> EpisodeSummary:
        self.active = False
        return EpisodeSummary(self.episode_id, outcome, self.steps, self.ret, self.path,
                              self.start_distance or 0.0,
                              max(stamp_ns - (stamp_ns if self.start_ns is None
                                              else self.start_ns), 0),
                              version)
