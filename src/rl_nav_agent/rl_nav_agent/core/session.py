"""One robot's episode session in the agent: phases, goal, reset bookkeeping, and what each
synchronised step means for the episode.

Pure: the agent node converts messages into the plain values used here, sends the reset
requests, commands and messages this class asks for, and nothing else.

Phases: IDLE (between episodes) -> RESETTING (a reset request is out) -> RUNNING -> IDLE,
and DONE when the agent has run all its episodes (or, without a reset service and with a
fixed goal, when that goal's episode ended). Without a reset service an episode starts
from IDLE straight to RUNNING, where the robot is, once it has a goal not yet ended.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.episode import Episode, EpisodeSummary, Transition
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.plan import PlanFollower, path_field
from rl_nav_agent.core.task import TaskConfig, shielded_command

START_TOLERANCE = 0.05        # m: the first observation of an episode is at its start
# A first observation older than its reset by less than this was delivered late; by more,
# the simulator restarted.
STALE_STEP_NS = 1_000_000_000


class Phase(enum.Enum):
    IDLE = 'idle'
    RESETTING = 'resetting'
    RUNNING = 'running'
    DONE = 'done'


@dataclass
class Step:
    """A synchronised step, in the cores' terms."""
    stamp_ns: int
    pose: tuple                   # x, y, yaw in the odometry frame
    scan: dict                    # ranges, angle_min, angle_increment, range_min, range_max
    contact: bool


@dataclass
class Observed:
    """What a step meant: an observation to act on (obs is None once the episode ended),
    the transition it closed (if any) and the outcome that ended the episode (if any)."""
    obs: np.ndarray | None
    distance: float = 0.0
    transition: Transition | None = None
    outcome: int | None = None
    restarted: bool = False       # time went back: the simulator restarted under us


@dataclass
class Record:
    """A finished episode, for evaluation reports and pictures."""
    seed: int
    goal: tuple | None
    poses: list
    outcome: int


@dataclass
class RobotSession:
    name: str
    obs_cfg: ObservationConfig
    task_cfg: TaskConfig
    goal: tuple | None = None
    goal_fresh: bool = False          # a goal not yet ended by reaching it or colliding
    phase: Phase = Phase.IDLE
    sequence: int = 0                 # of the next transition this robot sends
    next_episode_id: int = 0          # episodes started without a reset service
    seed: int = 0                     # of the current episode's reset
    start: tuple | None = None        # where the simulator says the episode starts
    last_stamp: int = -1              # of the last step; a jump back = simulator restarted
    reset_sent: float = 0.0           # monotonic time of the pending reset request
    early: object = None              # a step that arrived before the reset response
    ready: object = None              # a complete step waiting for the batched act
    trajectory: list = field(default_factory=list)
    follower: PlanFollower = field(default_factory=lambda: PlanFollower(0.0, 0))  # off
    observed: int = 0                 # steps observed, and those steered along a plan
    steered: int = 0                  # (its lookahead point) instead of the goal
    room: tuple | None = None         # (cells, origin, resolution) of the last map (progress
    #                                   'path'), in the odometry frame
    episode: Episode = field(init=False)

    def __post_init__(self):
        self.episode = Episode(self.obs_cfg, self.task_cfg)

    @property
    def ns(self) -> str:
        return f'{self.name}/' if self.name else ''

    # ---- progress 'path': the map's path lengths to the goal ---------------------------
    def take_map(self, cells, origin, resolution: float):
        """A map of the robot's room (progress 'path'): the running episode's path lengths
        come from it from the next step on (the step across the change counts the straight
        distance: no step mixes two maps)."""
        self.room = (np.asarray(cells), (float(origin[0]), float(origin[1])), float(resolution))
        self._use_path()

    def _use_path(self):
        if self.task_cfg.progress != 'path' or self.phase is not Phase.RUNNING:
            return
        field_ = None if self.room is None or self.episode.goal is None else \
            path_field(*self.room, self.episode.goal)
        self.episode.use_path(None if field_ is None else field_.path_distance)

    # ---- goals and episode starts ------------------------------------------------------
    def set_goal(self, goal):
        self.goal, self.goal_fresh = (float(goal[0]), float(goal[1])), True
        if self.phase is Phase.RUNNING:
            self.episode.goal = self.goal
            self._use_path()

    def start_here(self) -> bool:
        """Without a reset service: start an episode where the robot is, if it has a goal
        not yet ended; False if it has none."""
        if self.goal is None or not self.goal_fresh:
            return False
        self.phase = Phase.RUNNING
        self.episode.start(self.next_episode_id, self.goal, None)   # at its first step
        self.next_episode_id += 1
        self.start = None
        self.trajectory = []
        self._use_path()
        return True

    def begin_reset(self, now: float):
        self.phase = Phase.RESETTING
        self.reset_sent = now
        self.early = None

    def reset_overdue(self, now: float, timeout: float) -> bool:
        return self.phase is Phase.RESETTING and now - self.reset_sent > timeout

    def reset_failed(self):
        self.phase = Phase.IDLE

    def reset_done(self, episode_id: int, goal, start, seed: int, stamp_ns: int,
                   keep_goal: bool):
        """The reset's answer; returns a step that arrived early and belongs to this
        episode (act on it now), or None. keep_goal: the goal comes from elsewhere."""
        if not keep_goal or self.goal is None:
            self.goal = (float(goal[0]), float(goal[1]))
        self.start = (float(start[0]), float(start[1]))
        self.seed = seed
        self.episode.start(episode_id, self.goal, stamp_ns)
        self.last_stamp = stamp_ns
        self.trajectory = []
        self.phase = Phase.RUNNING
        self._use_path()
        early, self.early = self.early, None
        return early

    # ---- steps --------------------------------------------------------------------------
    def observe(self, step: Step) -> Observed | None:
        """Close the step that ends at this observation. None: not a step of this episode
        (from before the reset, or of the previous episode with the reset's stamp)."""
        t = step.stamp_ns
        ep = self.episode
        if t < self.last_stamp and ep.prev is None and self.last_stamp - t < STALE_STEP_NS:
            return None                 # a step from before the reset, delivered after it
        if t < self.last_stamp:         # the simulator was restarted under us
            return Observed(None, outcome=outcomes.ABORTED, restarted=True)
        self.last_stamp = t
        if ep.prev is None and self.start is not None and math.hypot(
                step.pose[0] - self.start[0], step.pose[1] - self.start[1]) > START_TOLERANCE:
            # a step of the previous episode with the reset's stamp (the simulator stepped
            # on its lockstep timeout before the reset): the episode has not begun yet
            return None
        steer = self.follower.subgoal(step.pose, ep.goal, t, ep.start_ns or 0)  # None: the goal
        self.observed += 1
        self.steered += steer is not None
        obs, distance = ep.observe(step.scan, step.pose, t, steer)
        self.trajectory.append(step.pose)
        closed = ep.close_step(obs, distance, step.contact)
        if closed is None:
            return Observed(obs, distance)
        tr, out = closed
        if out.terminated or out.truncated:
            return Observed(None, distance, tr, out.outcome)
        return Observed(obs, distance, tr)

    def act(self, obs, distance: float, action, log_prob: float, version: int):
        self.episode.act(obs, distance, action, log_prob, math.nan, version)

    def command(self, action, points) -> tuple[float, float]:
        """The (v, w) to send for the policy's action: the task's mapping (or a turn in place
        towards the plan), evasion of what the episode's last scan showed moving, the shield
        over points (core/task.py)."""
        return shielded_command(self.task_cfg, action, points, self.episode.tracked,
                                self.episode.scan, self.episode.turn)

    def next_sequence(self) -> int:
        self.sequence += 1
        return self.sequence - 1

    def finish(self, outcome: int, stamp_ns: int, version: int,
               has_reset: bool) -> tuple[EpisodeSummary, Record]:
        """End the episode. Without a reset service, a goal reached or a collision ends
        the goal too (a timeout does not: the next episode goes on toward it)."""
        summary = self.episode.finish(outcome, stamp_ns, version)
        record = Record(self.seed, self.goal, list(self.trajectory), outcome)
        if not has_reset and outcome != outcomes.TIMEOUT:
            self.goal_fresh = False
        self.phase = Phase.IDLE
        self.ready = None
        return summary, record


def without_reset(goal_source: str, goal, goal_fresh: bool) -> str:
    """What a robot with no reset service does next: 'start' an episode where it is (it
    has a goal not yet ended), or, by goal_source, 'done' (parameter: its fixed goal was
    reached or collided with), 'action' (the next goal comes from navigate_to_goal) or
    'wait' for a goal on goal_pose."""
    if goal is not None and goal_fresh:
        return 'start'
    return {'parameter': 'done', 'action': 'action'}.get(goal_source, 'wait')


ENDED = {outcomes.GOAL: 'goal reached', outcomes.COLLISION: 'collision'}


def ended_without_reset(outcome: int, steps: int, goal_source: str) -> str | None:
    """The log line of an episode that ended with no reset service to start the next one
    (the agent stops the robot); None after a timeout (the next episode goes on toward
    the same goal)."""
    if outcome == outcomes.TIMEOUT:
        return None
    then = ('done (goal_source parameter)' if goal_source == 'parameter'
            else 'robot stopped, waiting for a new goal')
    return f"{ENDED.get(outcome, 'episode aborted')} after {steps} steps; no reset " \
        f'service: {then}'


class EpisodeSchedule:
    """Which seed the next reset asks for: the given ones in order (evaluation), or training
    seeds drawn below the held-out range; and when the agent has run enough episodes."""

    def __init__(self, seeds, limit: int, rng: np.random.Generator, seed_base: int):
        self.seeds = list(seeds) or None
        self.limit, self.rng, self.seed_base = limit, rng, seed_base
        self.started = 0
        self.done = 0

    def exhausted(self) -> bool:
        return bool(self.limit) and self.started >= self.limit

    def next_seed(self) -> int | None:
        """The seed of the next episode (counted as started), None when none is left."""
        if self.exhausted():
            return None
        if self.seeds is not None:
            if self.started >= len(self.seeds):
                return None
            seed = self.seeds[self.started]
        else:
            seed = int(self.rng.integers(0, self.seed_base))
        self.started += 1
        return seed

    def finished(self):
        """An episode ended."""
        self.done += 1

    def start_unseeded(self) -> bool:
        """An episode without a reset (no seed); False when none is left."""
        if self.exhausted():
            return False
        self.started += 1
        return True

    def cancel(self):
        """The last started episode did not start after all (its reset failed)."""
        self.started -= 1
