"""Lockstep evaluation beside an asynchronous planner: hold a step for a fresh plan.

A lockstep simulator steps as soon as the agent answers, and a planner beside them (another
process: planner_node) plans from the odometry it receives and publishes a moment later:
at a few hundred steps a second its plans arrive for where the robot was many steps
before. On a robot, in real time, a plan arrives within the step it was made at. PlanWait
gives lockstep that timing: a step whose plan is not fresh (PlanFollower.fresh: made
since the episode began and, with a plan timeout, no older than it) is held for up to
wait_s wall seconds, and acted on when a fresh plan comes; the simulator waits for the
command meanwhile (its lockstep_timeout must be longer). A robot whose planner did not
answer in time is acted for at once until the planner's next plan (no crawl without a
planner), and `warn` says so; a plan that comes stale then is waited on again, the
simulator held until the planner has caught up (on loaded cores a planner that fell behind
once would otherwise stay behind for the episode). Never in real time: there a held step is
a command not sent.
"""

from __future__ import annotations

import time


class PlanWait:
    def __init__(self, wait_s: float, warn=lambda message: None, clock=time.monotonic):
        self.wait_s, self.warn, self.clock = wait_s, warn, clock
        self.since = {}          # robot -> wall time its current step began to wait
        self.given_up = {}       # robot -> stamp of the plan it was given up on after

    def holds(self, robot: str, follower, now_ns: int, since_ns: int = 0) -> bool:
        """True while robot's step at now_ns (step time) must wait for a fresh plan."""
        if self.wait_s <= 0 or follower.fresh(now_ns, since_ns):
            self.since.pop(robot, None)
            self.given_up.pop(robot, None)
            return False
        if robot in self.given_up:
            if self.given_up[robot] == follower.stamp_ns:
                return False     # no plan since it gave up
            del self.given_up[robot]
        first = self.since.setdefault(robot, self.clock())
        if self.clock() - first < self.wait_s:
            return True
        del self.since[robot]
        self.given_up[robot] = follower.stamp_ns
        self.warn(f'{robot or "robot"}: no fresh plan within plan_wait ({self.wait_s:g} s '
                  'wall): acting without one until the planner\'s next plan')
        return False
