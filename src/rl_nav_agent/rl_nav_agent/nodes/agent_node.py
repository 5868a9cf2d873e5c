"""agent_node: acts in a simulator (or on a robot) through topics, with the current policy.

Per robot (namespace `<robot>/`, or the node's own when `robots` is ['']):
  subscribes scan, odom, goal_pose (latched), contact (optional, rl_nav_msgs/Contact),
             plan (nav_msgs/Path, when evaluating with plan_lookahead > 0: core/plan.py),
             map (nav_msgs/OccupancyGrid, latched, with progress 'path': the reward's
             path lengths, core/task.py)
  publishes  cmd_vel (geometry_msgs/Twist, or TwistStamped)
  calls      reset (rl_nav_msgs/ResetEpisode) asynchronously at episode ends
and for all robots: publishes transition_batches (rl_nav_msgs/TransitionBatch, reliable,
depth 1000, nodes/transition_sender.py),
episode_results (rl_nav_msgs/EpisodeResult); subscribes policy_weights (latched).

The node converts messages and wires timers, subscriptions and the reset client; step
matching is core/step_sync.py, each robot's episode core/session.py (docs/CONTRACT.md says
what happens without a reset service, a goal topic or a contact topic), where the weights
come from nodes/weights_follower.py.
"""

from __future__ import annotations

import collections
import socket
import time

import numpy as np
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from rl_nav_common.complaints import Complaints
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_common.node_main import ConfigError, run
from rl_nav_common.ros_params import declare_table
from rl_nav_common.stamps import stamp_ns, time_msg
from rl_nav_agent.core import outcomes
from rl_nav_agent.core.plan import PlanFollower
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.plan_wait import PlanWait
from rl_nav_agent.core.session import (EpisodeSchedule, Phase, RobotSession,
                                       ended_without_reset, without_reset)
from rl_nav_agent.core.shield import scan_points
from rl_nav_agent.nodes import agent_params
from rl_nav_agent.nodes.agent_params import PARAMS  # noqa: F401 (the node's table)
from rl_nav_agent.nodes.messages import episode_result_msg, step_from_msgs, transition_msg
from rl_nav_agent.nodes.navigate_server import NavigateServer
from rl_nav_agent.nodes.robot_io import RobotIO
from rl_nav_agent.nodes.transition_sender import TransitionSender
from rl_nav_agent.nodes.weights_follower import WeightsFollower

RESET_TIMEOUT = 5.0           # wall s before a reset request is sent again
KEEP_RECORDS = 20
KEEP_RESULTS = 1000


class AgentNode(Node):
    def __init__(self, name: str = 'agent', policy: Policy | None = None, overrides=None,
                 context=None):
        super().__init__(name, context=context, parameter_overrides=[
            Parameter(k, value=v) for k, v in (overrides or {}).items()])
        self.p = p = declare_table(self, agent_params.PARAMS)
        self.complaints = Complaints(self.get_logger(), p['warn_period'], error=True)
        self.mode = p['mode'] if p['mode'] != 'auto' else (
            'evaluate' if p['policy_file'] else 'train')
        self.training = self.mode == 'train'
        self.obs_cfg = agent_params.observation_config(p)
        self.task_cfg = agent_params.task_config(p)
        self.policy = policy or Policy(self.obs_cfg.dim, 2, seed=p['seed'], backend='numpy')
        self.policy.layout = self.obs_cfg.layout
        self.weights = WeightsFollower(self, self.policy, self.complaints, p['policy_file'])
        self.rng = np.random.default_rng([p['seed'], 7])
        self.schedule = EpisodeSchedule([s for s in p['episode_seeds'] if s], p['episodes'],
                                        self.rng, EVAL_SEED_BASE)
        # EpisodeResult messages: all of an evaluation (for `evaluate`), the last
        # KEEP_RESULTS when training (a day of training must not grow the agent)
        self.results = (collections.deque(maxlen=KEEP_RESULTS) if self.training else [])
        self.trajectories = []       # session.Record of the last keep_records episodes
        self.keep_records = KEEP_RECORDS
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)   # housekeeping: wall time
        group = ReentrantCallbackGroup()
        self.sender = TransitionSender(self, p['transition_queue_depth'],
                                       readers=p['transition_readers'])
        self.publisher_id = p['publisher_id'] or (socket.gethostname()
                                                  + self.get_fully_qualified_name())
        self.robots, self.io, self.navigate = wire_robots(self, p, group)
        self.create_timer(0.5, self._start_idle_robots, clock=self.steady)
        self.create_timer(0.5, self.sender.flush, clock=self.steady)
        self.create_timer(0.1, self._flush_ready, clock=self.steady)   # a silent robot
        self.get_logger().info(
            f"{self.mode}: {len(self.robots)} robot(s) {p['robots']}, observation "
            f'{self.obs_cfg.dim} values, policy version {self.policy.version}')

    # ---- episodes ---------------------------------------------------------------------
    def _start_idle_robots(self):
        now = time.monotonic()
        for r in self.robots:
            if r.reset_overdue(now, RESET_TIMEOUT):
                self.get_logger().warning(f'{r.ns}reset: no answer in {RESET_TIMEOUT} s, '
                                          'asking again')
                self.schedule.cancel()
                r.reset_failed()
            if r.phase is Phase.IDLE:
                self._request_reset(r)

    def _request_reset(self, r: RobotSession):
        client = self.io[r.name].reset_client
        if self.schedule.exhausted():
            r.phase = Phase.DONE
        elif client is None:            # no reset service: start where the robot is
            then = without_reset(self.p['goal_source'], r.goal, r.goal_fresh)
            if then == 'start' and self.schedule.start_unseeded():
                r.start_here()
            elif then == 'done':
                r.phase = Phase.DONE    # fixed_goal reached (or a collision): finished
            elif then == 'wait':
                self.get_logger().info(
                    f"{r.ns}waiting for a{' new' if r.goal else ''} goal on "
                    f"{self.resolve_topic_name(r.ns + 'goal_pose')} (no reset service)",
                    throttle_duration_sec=10.0)
        elif client.service_is_ready() and (self.plan_wait.wait_s <= 0   # else retried
                                            or self.io[r.name].planner_up()):   # by the timer
            seed = self.schedule.next_seed()
            if seed is None:
                r.phase = Phase.DONE
                return
            r.begin_reset(time.monotonic())
            self.io[r.name].sync.on_reset()
            self.io[r.name].request_reset(seed, lambda f, r=r, s=seed: self._on_reset(r, f, s))

    def _on_reset(self, r: RobotSession, future, seed: int):
        if r.phase is not Phase.RESETTING:
            return                      # an answer we had given up on
        response = future.result()
        if response is None or not response.success:
            self.get_logger().error(f'{r.ns}reset (seed {seed}) failed: '
                                    f"{getattr(response, 'message', 'no response')}")
            self.schedule.cancel()
            r.reset_failed()
            return
        t = stamp_ns(response.stamp)
        goal, start = response.goal_pose.pose.position, response.start_pose.pose.position
        self.io[r.name].sync.drop_scan_before(t)
        early = r.reset_done(response.episode_id, (goal.x, goal.y), (start.x, start.y), seed,
                             t, keep_goal=self.p['goal_source'] != 'auto')
        if early is not None and stamp_ns(early['scan'].header.stamp) >= t:
            r.ready = early
            self._act_ready()

    def _on_goal(self, r: RobotSession, x: float, y: float):
        if self.p['goal_source'] not in ('parameter', 'action'):
            r.set_goal((x, y))

    def abort_episode(self, r: RobotSession):
        """End r's running episode now, ABORTED (the navigate action's cancel)."""
        if r.phase is Phase.RUNNING:
            self._finish(r, outcomes.ABORTED, time_msg(self.io[r.name].last_step_ns or 0))

    # ---- synchronised steps -----------------------------------------------------------
    def _on_step(self, r: RobotSession, entry: dict):
        if r.name in self.navigate:
            self.navigate[r.name].stepped()
        if r.phase is Phase.RUNNING:
            if r.ready is not None:     # a newer step while waiting for the others
                self._act_ready(force=True)
            r.ready = entry
            self._act_ready()
        elif r.phase is Phase.RESETTING:
            r.early = entry

    def _act_ready(self, force: bool = False):
        """Act for every robot with a complete step, in one batched policy call, once all
        running robots have one (or when forced: a robot is a step ahead, or the timer)."""
        running = [r for r in self.robots if r.phase is Phase.RUNNING]
        ready = [r for r in running if r.ready is not None]
        if not ready or (not force and len(ready) < len(running)):
            return
        acting = []
        for r in ready:
            if self.plan_wait.holds(r.name, r.follower, stamp_ns(r.ready['scan'].header.stamp),
                                    r.episode.start_ns or 0):
                continue               # acted on when its plan comes (_on_plan)
            entry, r.ready = r.ready, None
            seen = self._observe(r, entry)
            if seen is not None:
                acting.append((r, seen, entry['scan']))
        if not acting:
            return
        actions, log_probs, raws = self.policy.step(
            np.stack([s.obs for _, s, _ in acting]), self.training,
            self.p['exploration_noise'], self.rng)
        for (r, seen, scan), action, log_prob, raw in zip(acting, actions, log_probs, raws):
            r.act(seen.obs, seen.distance, raw, float(log_prob), self.policy.version)
            v, w = r.command(action, shield_points(self.task_cfg, scan))
            self.io[r.name].command(v, w)

    def _flush_ready(self):
        self._act_ready(force=True)

    def _observe(self, r: RobotSession, entry):
        """The step's meaning for r's episode: publish what it closed, finish the episode
        if it ended; the Observed to act on, or None."""
        scan = entry['scan']
        seen = r.observe(step_from_msgs(entry, self.task_cfg.collision_distance))
        if seen is None:
            return None
        if seen.restarted:
            self.get_logger().warning(
                f'{r.ns}time went back ({r.last_stamp * 1e-9:.2f} -> '
                f'{stamp_ns(scan.header.stamp) * 1e-9:.2f} s): episode aborted')
        if seen.transition is not None and self.training:
            self.sender.send(transition_msg(r.name or self.get_namespace(),
                                            r.next_sequence(), seen.transition,
                                            scan.header.stamp, self.publisher_id,
                                            self.obs_cfg.layout, self.task_cfg.reward_layout))
        if seen.outcome is not None:
            self._finish(r, seen.outcome, scan.header.stamp)
            return None
        return seen

    def _finish(self, r: RobotSession, outcome: int, stamp):
        client = self.io[r.name].reset_client
        summary, record = r.finish(outcome, stamp_ns(stamp), self.policy.version,
                                   has_reset=client is not None)
        msg = episode_result_msg(summary, r.name or self.get_namespace(), stamp,
                                 not self.training, r.seed)
        self.sender.result(msg)
        self.results.append(msg)
        if r.name in self.navigate:
            self.navigate[r.name].episode_ended(outcome)
        self.trajectories = (self.trajectories + [record])[-self.keep_records:]
        self.schedule.finished()
        if not self.training:
            self.get_logger().info(
                f"{r.ns}episode {self.schedule.done}: {outcomes.name(outcome)} after "
                f'{msg.steps} steps ({stamp_ns(msg.sim_duration) * 1e-9:.1f} s sim time)'
                + (f', seed {r.seed}' if client is not None else ''))
        # Without a reset service: stop the robot (with one, the reset does that, and a
        # command now would make a lockstep simulator step).
        if client is None:
            self.io[r.name].command(0.0, 0.0)
            note = ended_without_reset(outcome, msg.steps, self.p['goal_source'])
            if note:
                self.get_logger().info(r.ns + note)
        self._request_reset(r)

    # ---- the end ----------------------------------------------------------------------
    def finished(self) -> bool:
        return all(r.phase is Phase.DONE for r in self.robots)

    def close(self) -> str:
        """Send what is batched and wait (at most 2 s) for it to be acknowledged."""
        self.sender.flush_and_wait(timeout=2.0)
        return f'{self.schedule.done} episode(s) finished'


def wire_robots(node: AgentNode, p: dict, group):
    """A RobotSession and its RobotIO per name in p['robots'], and a navigate action server
    per robot with goal_source 'action': (sessions, {name: io}, {name: server}); and the
    node's PlanWait (plan_wait)."""
    robots, io = [], {}
    follows = p['plan_lookahead'] > 0 and not node.training    # plans subscribed
    node.plan_wait = PlanWait(p['plan_wait'] if follows else 0.0, lambda text: (
        node.get_logger().warning(text, throttle_duration_sec=p['warn_period'])))

    def on_plan(r: RobotSession, points, stamp: int):
        r.follower.take(points, stamp)
        if r.ready is not None:          # a step held for it (plan_wait)
            node._flush_ready()

    def on_map(r: RobotSession, cells, origin, resolution: float):
        r.take_map(cells, origin, resolution)
        node.get_logger().info(
            f"{r.ns}progress 'path': rewards from a map of {cells.shape[1]} x "
            f'{cells.shape[0]} cells of {resolution:g} m', throttle_duration_sec=60.0)

    for name in p['robots']:
        r = RobotSession(name, node.obs_cfg, node.task_cfg)
        r.follower = PlanFollower(p['plan_lookahead'], int(p['plan_timeout'] * 1e9))
        io[name] = RobotIO(node, r.ns, p, lambda e, r=r: node._on_step(r, e),
                           lambda x, y, r=r: node._on_goal(r, x, y), group,
                           (lambda pts, t, r=r: on_plan(r, pts, t)) if follows else None,
                           (lambda c, o, res, r=r: on_map(r, c, o, res))
                           if node.task_cfg.progress == 'path' else None)
        if p['goal_source'] == 'parameter':
            r.set_goal(p['fixed_goal'])
        robots.append(r)
    if p['goal_source'] != 'action':
        return robots, io, {}
    if p['use_reset']:
        raise ConfigError('parameter goal_source: action drives from where the robot is; '
                          'set use_reset:=false as well')
    return robots, io, {r.name: NavigateServer(node, r, io[r.name]) for r in robots}


def shield_points(task_cfg, scan):
    """The scan's points for the safety shield (core/shield.py), None with no shield."""
    if task_cfg.shield_radius <= 0:
        return None
    return scan_points(scan.ranges, scan.angle_min, scan.angle_increment,
                       scan.range_min, scan.range_max)


def main(args=None):
    run(AgentNode, 'agent', args)


if __name__ == '__main__':
    main()
