"""The navigate_to_goal action of one robot (rl_nav_msgs/action/NavigateToGoal), served by
agent_node with goal_source:=action, as a Nav2 user sends NavigateToPose.

A goal is a position in the odometry frame; there is no tf2 here, so a goal stamped in
another frame is aborted with the reason (a goal sent before the first odometry waits up
to STALL_S for it: that says the frame). An accepted goal becomes the robot's goal: the
agent drives toward it from where the robot is (no reset), in episodes of max_steps; an
episode cut by max_steps is driven on and counted as a recovery. The goal ends:

- reached, or in a collision: the episode's outcome;
- cancelled: the robot is stopped at once (a zero command), the episode aborted;
- pre-empted by a newer goal: ABORTED for the old one, the robot drives on to the new;
- time_allowance (sim time) spent: TIMEOUT, the robot stopped;
- no complete step (scan and odometry) for STALL_S wall seconds: ABORTED, the robot told
  to stop (the simulator or drivers stopped publishing).

When a goal is not reached, the result says whether the last scan shows an obstacle
between the robot and the goal nearer than the goal (a goal inside or behind one: a
mapless policy cannot know before it looks). Feedback goes out every FEEDBACK_NS of sim
time (a lockstep simulator runs faster than real time): the straight-line distance
remaining, the sim time since acceptance, the recoveries.
"""

from __future__ import annotations

import math
import time

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.duration import Duration
from rclpy.task import Future

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.session import Phase
from rl_nav_msgs.action import NavigateToGoal

STALL_S = 3.0                 # wall s without a complete step before a goal is aborted
FEEDBACK_NS = 500_000_000     # sim time between feedback messages
RESULT = NavigateToGoal.Result
CANCELED = RESULT.OUTCOME_CANCELED


def duration_msg(ns: int):
    return Duration(nanoseconds=max(int(ns), 0)).to_msg()


def obstacle_toward(scan, pose, goal) -> str | None:
    """Words for an obstacle the scan shows between the robot and the goal, nearer than
    the goal, or None (no scan, the goal outside the scan's field, or the way clear)."""
    if scan is None or pose is None:
        return None
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    distance = math.hypot(dx, dy)
    bearing = math.atan2(dy, dx) - pose[2]
    bearing = math.atan2(math.sin(bearing), math.cos(bearing))
    i = round((bearing - scan.angle_min) / scan.angle_increment)
    if not 0 <= i < len(scan.ranges):
        return None
    near = [r for r in scan.ranges[max(i - 2, 0):i + 3] if math.isfinite(r) and r > 0]
    if near and min(near) < distance - 0.05:
        return (f'the scan reads {min(near):.2f} m toward the goal, {distance:.2f} m away: '
                'the goal is inside or behind an obstacle')
    return None


class NavigateServer:
    def __init__(self, agent, robot, io):
        self.agent, self.robot, self.io = agent, robot, io
        self.log = agent.get_logger()
        self.active = None             # the goal being driven to: a dict, see _execute
        self.odom_wait = None          # (Future, monotonic start): a goal awaiting odometry
        ns = robot.ns
        self.server = ActionServer(
            agent, NavigateToGoal, ns + 'navigate_to_goal', self._execute,
            goal_callback=lambda _: GoalResponse.ACCEPT,
            cancel_callback=lambda _: CancelResponse.ACCEPT,
            handle_accepted_callback=self._accepted)
        agent.create_timer(0.1, self._watch, clock=agent.steady)

    # ---- goals in -------------------------------------------------------------------------
    def _accepted(self, handle):
        """Pre-emption: the goal being driven to ends ABORTED; the new one executes."""
        if self.active is not None:
            self._end(RESULT.OUTCOME_ABORTED, 'pre-empted by a newer goal', stop=False)
        handle.execute()

    async def _execute(self, handle):
        goal = handle.request.pose
        if not self.io.odom_frame:     # its frame is checked against odometry's: wait
            self.odom_wait = (Future(executor=self.agent.executor), time.monotonic())
            await self.odom_wait[0]
            self.odom_wait = None
        frame, odom = goal.header.frame_id, self.io.odom_frame
        future = Future(executor=self.agent.executor)
        xy = (goal.pose.position.x, goal.pose.position.y)
        if not odom:
            handle.abort()
            return RESULT(outcome=RESULT.OUTCOME_ABORTED, message=(
                f'no odometry for {STALL_S:.0f} s: the goal\'s frame cannot be checked and '
                'the robot cannot drive'))
        if frame and frame != odom:
            handle.abort()
            return RESULT(outcome=RESULT.OUTCOME_ABORTED, message=(
                f"the goal is in frame '{frame}', the odometry in '{odom}': this agent "
                'has no tf2, so send goals in the odometry frame'))
        if not all(map(math.isfinite, xy)):
            handle.abort()
            return RESULT(outcome=RESULT.OUTCOME_ABORTED,
                          message=f'the goal {xy} is not finite')
        allowance = Duration.from_msg(handle.request.time_allowance).nanoseconds
        self.active = {'handle': handle, 'future': future, 'goal': xy,
                       'start_ns': self.io.last_step_ns, 'allowance': allowance,
                       'recoveries': 0, 'wall': time.monotonic(), 'feedback': None}
        self.robot.set_goal(xy)
        self.log.info(f'{self.robot.ns}navigate_to_goal: driving to ({xy[0]:.2f}, '
                      f'{xy[1]:.2f})' + (f', {allowance * 1e-9:.0f} s allowed'
                                         if allowance else ''))
        outcome, message, remaining, elapsed = await future
        result = RESULT(outcome=outcome, message=message, distance_remaining=remaining,
                        navigation_time=duration_msg(elapsed))
        if outcome == RESULT.OUTCOME_GOAL_REACHED:
            handle.succeed()
        elif outcome == CANCELED:
            handle.canceled()
        else:
            handle.abort()
        return result

    # ---- what the agent tells it ----------------------------------------------------------
    def episode_ended(self, outcome: int):
        """An episode of this robot ended (agent_node's _finish)."""
        if self.active is None:
            return
        if outcome == outcomes.TIMEOUT:          # max_steps: driven on toward the goal
            self.active['recoveries'] += 1
            return
        why = {outcomes.GOAL: 'goal reached', outcomes.COLLISION: 'collision'}.get(
            outcome, 'episode aborted')
        if outcome != outcomes.GOAL:
            why += self._obstacle_note()
        self._end(outcome, why, stop=False)       # the agent stopped the robot already

    # ---- the watch: feedback, cancel, time allowance, a silent robot ---------------------
    def _watch(self):
        if self.odom_wait is not None and not self.odom_wait[0].done() \
                and time.monotonic() - self.odom_wait[1] > STALL_S:
            self.odom_wait[0].set_result(False)
        goal = self.active
        if goal is None:
            return
        now = time.monotonic()
        if goal['handle'].is_cancel_requested:
            self._end(CANCELED, 'cancelled', stop=True)
            return
        last_step = self.io.last_step_wall
        if now - max(last_step or 0.0, goal['wall']) > STALL_S:
            self._end(RESULT.OUTCOME_ABORTED, f'no complete step (scan and odometry) for '
                      f'{STALL_S:.0f} s: the simulator or the drivers stopped publishing',
                      stop=True)
            return
        if goal['allowance'] and self._elapsed() > goal['allowance']:
            self._end(RESULT.OUTCOME_TIMEOUT, 'time_allowance spent' + self._obstacle_note(),
                      stop=True)
            return

    def stepped(self):
        """A complete step of this robot arrived (agent_node's _on_step): feedback."""
        if self.odom_wait is not None and not self.odom_wait[0].done():
            self.odom_wait[0].set_result(True)     # odometry's frame is known now
        goal, now = self.active, self.io.last_step_ns
        if goal is None or now is None:
            return
        if goal['start_ns'] is None:
            goal['start_ns'] = now
        if goal['feedback'] is None or now - goal['feedback'] >= FEEDBACK_NS:
            goal['feedback'] = now
            goal['handle'].publish_feedback(NavigateToGoal.Feedback(
                distance_remaining=self._remaining(),
                navigation_time=duration_msg(self._elapsed()),
                number_of_recoveries=goal['recoveries']))

    def _elapsed(self, goal=None) -> int:
        """Sim ns since goal (the active one) was accepted."""
        start, last = (goal or self.active)['start_ns'], self.io.last_step_ns
        return 0 if start is None or last is None else last - start

    def _remaining(self, goal=None) -> float:
        """Straight-line m from the robot to goal (the active one)."""
        pose, xy = self.io.last_pose, (goal or self.active)['goal']
        return math.nan if pose is None else float(math.hypot(xy[0] - pose[0],
                                                              xy[1] - pose[1]))

    def _obstacle_note(self) -> str:
        note = obstacle_toward(self.io.last_scan, self.io.last_pose, self.active['goal'])
        return f'; {note}' if note else ''

    def _end(self, outcome: int, message: str, stop: bool):
        goal, self.active = self.active, None
        if stop:                                   # at once, and the episode with it
            self.io.command(0.0, 0.0)
            self.agent.abort_episode(self.robot)
        self.log.info(f'{self.robot.ns}navigate_to_goal: {message}')
        if not goal['future'].done():
            goal['future'].set_result((outcome, message, self._remaining(goal),
                                       self._elapsed(goal)))
        if self.robot.phase is Phase.IDLE:
            self.robot.goal_fresh = False          # no goal to drive on to
