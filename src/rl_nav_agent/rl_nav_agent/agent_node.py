"""agent_node: acts in a simulator (or on a robot) through topics, with the current policy.

Per robot (namespace `<robot>/`, or the node's own when `robots` is ['']):
  subscribes scan, odom, goal_pose (latched), contact (optional, rl_nav_msgs/Contact)
  publishes  cmd_vel (geometry_msgs/Twist)
  calls      reset (rl_nav_msgs/ResetEpisode) asynchronously at episode ends
and for all robots: publishes transition_batches (rl_nav_msgs/TransitionBatch, reliable,
depth 1000; or single rl_nav_msgs/Transition on transitions with transition_batch 1),
episode_results (rl_nav_msgs/EpisodeResult); subscribes policy_weights (latched).

Each control step starts when a robot's scan and odometry of the same stamp (and its
contact message, when the simulator publishes one) have arrived; with sync:=latest, at each
scan, with the odometry nearest after it (docs/CONTRACT.md). Without a reset service
(use_reset:=false) episodes start where the robot is, with a goal from goal_pose or the
fixed_goal parameter.
"""

from __future__ import annotations

import math
import time

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import (Contact, EpisodeResult, PolicyWeights, Transition,
                             TransitionBatch)
from rl_nav_msgs.srv import ResetEpisode
from rl_nav_agent import shutdown
from rl_nav_agent.episode import Episode
from rl_nav_agent.messages import msg_to_bundle, stamp_ns, transition_msg
from rl_nav_agent.observation import ObservationConfig, yaw_from_quaternion
from rl_nav_agent.policy import Policy
from rl_nav_agent.ros_params import declare
from rl_nav_agent.task import ABORTED, TaskConfig, action_to_command, collided_from_scan
from rl_nav_agent.weights import WeightsError

SENSOR = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
EVAL_SEED_BASE = 1_000_000
RESET_TIMEOUT = 5.0           # wall s before a reset request is sent again
START_TOLERANCE = 0.05        # m: the first observation of an episode is at its start
# A first observation older than its reset by less than this was delivered late; by more,
# the simulator restarted.
STALE_STEP_NS = 1_000_000_000

PARAMS = [
    ('robots', [''], "Robot namespaces served by this process ([''] = the node's own)"),
    ('mode', 'train', "'train' (stochastic policy, transitions published) or 'evaluate' "
     '(deterministic policy)'),
    ('seed', 0, 'Seed of action sampling and of training episode seeds'),
    ('episodes', 0, 'Stop after this many finished episodes (0 = run until stopped)'),
    ('episode_seeds', [0], 'Reset seeds used in order (evaluation); [0] = draw training seeds'),
    ('use_reset', True, 'Start episodes through the simulator reset service; false: the '
     'next episode starts where the robot is (see docs/CONTRACT.md)'),
    ('goal_source', 'auto', "Episode goals: 'auto' (the reset response, updated by "
     "goal_pose; goal_pose alone without a reset service), 'topic' (goal_pose only), "
     "'parameter' (fixed_goal)"),
    ('fixed_goal', [0.0, 0.0], "Goal x, y in the odometry frame, m, with goal_source "
     "'parameter'"),
    ('sensor_qos', 'reliable', "QoS of the scan/odom/contact subscriptions: 'reliable' "
     "(lockstep simulators; loses nothing) or 'best_effort' (matches sensor-QoS publishers "
     'of other simulators and robots)'),
    ('sync', 'stamp', "How a step's messages are matched: 'stamp' (scan, odom and contact "
     "with one stamp: lockstep simulators) or 'latest' (each scan with the newest odometry "
     'and contact within max_odom_age: drivers and free-running simulators)'),
    ('max_odom_age', 0.1, "With sync 'latest': odometry (or contact) stamped more than "
     'this from the scan, s, cannot complete its step'),
    ('use_contact', 'auto', "Collision signal: 'auto' (contact topic when published, else "
     "scan), 'contact', or 'scan'"),
    ('sectors', 20, 'Lidar sectors in the observation'),
    ('sector_fov', 2 * math.pi, 'Arc covered by the sectors, rad'),
    ('max_range', 3.5, 'Sector distances are divided by this, m'),
    ('max_goal_distance', 10.0, 'Goal distances are divided by this, m'),
    ('goal_tolerance', 0.3, 'Goal reached within this distance, m'),
    ('progress_weight', 1.0, 'Reward per m of progress toward the goal'),
    ('goal_reward', 10.0, 'Reward for reaching the goal'),
    ('collision_penalty', 10.0, 'Penalty for a collision'),
    ('step_cost', 0.01, 'Penalty per step'),
    ('max_steps', 400, 'Steps before an episode is truncated'),
    ('collision_distance', 0.2, 'Scan fallback: a range below this is a collision, m'),
    ('max_linear_velocity', 0.5, 'v at action +1, m/s'),
    ('min_linear_velocity', 0.0, 'v at action -1, m/s'),
    ('max_angular_velocity', 2.0, '|w| at action +-1, rad/s'),
    ('transition_batch', 16, 'Transitions per TransitionBatch on transition_batches (sent '
     'when full, at episode ends and every 0.5 s); 1 = single Transition messages on '
     'transitions'),
    ('exploration_noise', 0.1, 'Gaussian action noise std for deterministic actors (TD3, '
     'DDPG) when training'),
]


class _Robot:
    def __init__(self, name: str):
        self.name = name
        self.ns = f'{name}/' if name else ''
        self.pending = {}            # stamp -> {'scan': msg, 'odom': msg, 'contact': msg}
        self.goal = None
        self.goal_fresh = False      # a goal not yet ended by reaching it or colliding
        self.sequence = 0
        self.state = 'idle'          # idle -> resetting -> running
        self.next_episode_id = 0
        self.contact_seen = False
        self.contact_published = False   # a contact publisher exists (graph, cached)
        self.contact_checked = -1e9
        self.latest = {}             # sync latest: newest scan/odom/contact, arrival no.
        self.latest_used = {'odom'}
        self.arrivals = 0
        self.early = None            # a step that arrived before the reset response
        self.ready = None            # a complete step waiting for the batch
        self.start = None            # where the simulator says the episode starts
        self.trajectory = []         # poses of the current episode
        self.last_stamp = -1         # of the last step; a jump back = simulator restarted
        self.reset_sent = 0.0        # wall time of the pending reset request


class AgentNode(Node):
    def __init__(self, name: str = 'agent', policy: Policy | None = None, overrides=None,
                 context=None):
        from rclpy.parameter import Parameter
        super().__init__(name, context=context, parameter_overrides=[
            Parameter(k, value=v) for k, v in (overrides or {}).items()])
        self.p = declare(self, PARAMS)
        p = self.p
        if p['mode'] not in ('train', 'evaluate'):
            raise ValueError(f"parameter mode: {p['mode']!r} is not 'train' or 'evaluate'")
        if p['sensor_qos'] not in ('reliable', 'best_effort'):
            raise ValueError(f"parameter sensor_qos: {p['sensor_qos']!r} is not 'reliable' or "
                             "'best_effort'")
        sensor = SENSOR if p['sensor_qos'] == 'reliable' else qos_profile_sensor_data
        if p['sync'] not in ('stamp', 'latest'):
            raise ValueError(f"parameter sync: {p['sync']!r} is not 'stamp' or 'latest'")
        if not (math.isfinite(p['max_odom_age']) and p['max_odom_age'] >= 0):
            raise ValueError(f"parameter max_odom_age: must be a finite number >= 0, got "
                             f"{p['max_odom_age']}")
        self.max_age_ns = int(p['max_odom_age'] * 1e9)
        if p['use_contact'] not in ('auto', 'contact', 'scan'):
            raise ValueError(f"parameter use_contact: {p['use_contact']!r} is not one of "
                             "'auto', 'contact', 'scan'")
        if p['goal_source'] not in ('auto', 'topic', 'parameter'):
            raise ValueError(f"parameter goal_source: {p['goal_source']!r} is not one of "
                             "'auto', 'topic', 'parameter'")
        fixed = [float(v) for v in p['fixed_goal']]
        if p['goal_source'] == 'parameter' and (
                len(fixed) != 2 or not all(math.isfinite(v) for v in fixed)):
            raise ValueError(f"parameter fixed_goal: need two finite numbers [x, y], got "
                             f"{p['fixed_goal']}")
        self.training = p['mode'] == 'train'
        self.obs_cfg = ObservationConfig(p['sectors'], p['max_range'], p['max_goal_distance'],
                                         p['sector_fov'])
        self.task_cfg = TaskConfig(
            p['goal_tolerance'], p['progress_weight'], p['goal_reward'],
            p['collision_penalty'], p['step_cost'], p['max_steps'], p['collision_distance'],
            p['max_linear_velocity'], p['min_linear_velocity'], p['max_angular_velocity'])
        self.policy = policy or Policy(self.obs_cfg.dim, 2, seed=p['seed'])
        self.rng = np.random.default_rng([p['seed'], 7])
        self.seeds = [s for s in p['episode_seeds'] if s] or None
        self.episodes_done = 0
        self.episodes_started = 0
        self.results = []            # EpisodeResult messages (kept for `evaluate`)
        self.trajectories = []       # (seed, goal, poses, outcome) of the last episodes
        self.keep_trajectories = 20
        self.rejected_weights = 0
        group = ReentrantCallbackGroup()
        self.transition_pub = self.create_publisher(Transition, 'transitions', STREAM)
        self.batch_pub = self.create_publisher(TransitionBatch, 'transition_batches', STREAM)
        self.batch = []
        self.result_pub = self.create_publisher(EpisodeResult, 'episode_results', STREAM)
        self.create_subscription(PolicyWeights, 'policy_weights', self._on_weights, LATCHED)
        self.robots = []
        for name in p['robots']:
            r = _Robot(name)
            r.episode = Episode(self.obs_cfg, self.task_cfg)
            r.cmd_pub = self.create_publisher(Twist, r.ns + 'cmd_vel', SENSOR)
            r.contact_topic = self.resolve_topic_name(r.ns + 'contact')
            self.create_subscription(LaserScan, r.ns + 'scan',
                                     lambda m, r=r: self._on_part(r, 'scan', m), sensor)
            self.create_subscription(Odometry, r.ns + 'odom',
                                     lambda m, r=r: self._on_part(r, 'odom', m), sensor)
            self.create_subscription(Contact, r.ns + 'contact',
                                     lambda m, r=r: self._on_part(r, 'contact', m), sensor)
            self.create_subscription(PoseStamped, r.ns + 'goal_pose',
                                     lambda m, r=r: self._on_goal(r, m), LATCHED)
            r.reset_client = (self.create_client(ResetEpisode, r.ns + 'reset',
                                                 callback_group=group)
                              if p['use_reset'] else None)
            if p['goal_source'] == 'parameter':
                r.goal, r.goal_fresh = (fixed[0], fixed[1]), True
            self.robots.append(r)
        self.create_timer(0.5, self._start_idle_robots)
        self.create_timer(0.5, self._flush)
        self.create_timer(0.1, self._flush_ready)   # never wait long for a silent robot
        self.get_logger().info(
            f"{p['mode']}: {len(self.robots)} robot(s) {p['robots']}, observation "
            f'{self.obs_cfg.dim} values, policy version {self.policy.version}')

    # ---- episodes ---------------------------------------------------------------------
    def _start_idle_robots(self):
        now = time.monotonic()
        for r in self.robots:
            if r.state == 'resetting' and now - r.reset_sent > RESET_TIMEOUT:
                self.get_logger().warning(f'{r.ns}reset: no answer in {RESET_TIMEOUT} s, '
                                          'asking again')
                self.episodes_started -= 1
                r.state = 'idle'
            if r.state == 'idle':
                self._request_reset(r)

    def _episode_seed(self):
        if self.seeds is not None:
            if self.episodes_started >= len(self.seeds):
                return None
            return self.seeds[self.episodes_started]
        return int(self.rng.integers(0, EVAL_SEED_BASE))

    def _request_reset(self, r: _Robot):
        if self.p['episodes'] and self.episodes_started >= self.p['episodes']:
            r.state = 'done'
            return
        if r.reset_client is None:      # no reset service: start where the robot is
            if r.goal is not None and r.goal_fresh:
                r.state = 'running'
                r.episode.start(r.next_episode_id, r.goal, None)   # at its first step
                r.next_episode_id += 1
                r.start = None
                r.trajectory = []
                self.episodes_started += 1
            elif self.p['goal_source'] == 'parameter':
                r.state = 'done'            # fixed_goal reached (or a collision): finished
            else:
                self.get_logger().info(
                    f"{r.ns}waiting for a{' new' if r.goal else ''} goal on "
                    f"{self.resolve_topic_name(r.ns + 'goal_pose')} (no reset service)",
                    throttle_duration_sec=10.0)
            return
        if not r.reset_client.service_is_ready():
            return                      # retried by the timer
        seed = self._episode_seed()
        if seed is None:
            r.state = 'done'
            return
        r.state = 'resetting'
        r.reset_sent = time.monotonic()
        r.early = None
        r.pending.clear()
        r.latest.pop('scan', None)      # sync latest: a scan still waiting is the old episode's
        self.episodes_started += 1
        future = r.reset_client.call_async(ResetEpisode.Request(use_seed=True, seed=seed))
        future.add_done_callback(lambda f, r=r, seed=seed: self._on_reset(r, f, seed))

    def _on_reset(self, r: _Robot, future, seed):
        if r.state != 'resetting':
            return                      # an answer we had given up on
        response = future.result()
        if response is None or not response.success:
            self.get_logger().error(f'{r.ns}reset (seed {seed}) failed: '
                                    f"{getattr(response, 'message', 'no response')}")
            self.episodes_started -= 1
            r.state = 'idle'
            return
        if self.p['goal_source'] == 'auto' or r.goal is None:
            goal = response.goal_pose.pose.position
            r.goal = (goal.x, goal.y)
        start = response.start_pose.pose.position
        r.start = (start.x, start.y)
        r.seed = seed
        r.episode.start(response.episode_id, r.goal, stamp_ns(response.stamp))
        r.last_stamp = stamp_ns(response.stamp)
        waiting = r.latest.get('scan')
        if waiting is not None and stamp_ns(waiting[0].header.stamp) < r.last_stamp:
            r.latest.pop('scan')        # sync latest: stepped before the reset, not a restart
        r.trajectory = []
        r.state = 'running'
        if r.early is not None and stamp_ns(r.early['scan'].header.stamp) >= stamp_ns(
                response.stamp):
            r.ready, r.early = r.early, None
            self._act_ready()

    def _on_goal(self, r: _Robot, msg):
        if self.p['goal_source'] == 'parameter':
            return
        r.goal, r.goal_fresh = (msg.pose.position.x, msg.pose.position.y), True
        if r.state == 'running':
            r.episode.goal = r.goal

    # ---- synchronised steps -----------------------------------------------------------
    def _expects_contact(self, r: _Robot) -> bool:
        mode = self.p['use_contact']
        if mode != 'auto':
            return mode == 'contact'
        if r.contact_seen:
            return True
        now = time.monotonic()
        if now - r.contact_checked > 1.0:   # a graph query: not on every step
            r.contact_checked = now
            r.contact_published = self.count_publishers(r.contact_topic) > 0
        return r.contact_published

    def _latest_entry(self, r: _Robot, kind: str, msg):
        """sync latest: one step per scan, completed by the first odometry (and contact)
        that is at most max_odom_age from the scan and not older than it, or else arrived
        after it; None while the scan waits (a newer scan replaces it)."""
        r.arrivals += 1
        if kind == 'scan':
            if r.latest.get('scan') is not None and 'odom' not in r.latest_used:
                self.get_logger().warning(
                    f"{r.ns}no odometry within max_odom_age ({self.p['max_odom_age']} s) of "
                    'a scan: step skipped', throttle_duration_sec=5.0)
            r.latest_used = set()
        r.latest[kind] = (msg, r.arrivals)
        scan = r.latest.get('scan')
        if scan is None:
            return None
        t_scan = stamp_ns(scan[0].header.stamp)
        parts = ['odom'] + (['contact'] if self._expects_contact(r) else [])
        entry = {'scan': scan[0]}
        for part in parts:
            got = r.latest.get(part)
            if got is None:
                return None
            t = stamp_ns(got[0].header.stamp)
            if abs(t - t_scan) > self.max_age_ns or (t < t_scan and got[1] < scan[1]):
                return None
            entry[part] = got[0]
        r.latest['scan'] = None             # this scan's step is made
        r.latest_used = set(entry)
        return entry

    def _on_part(self, r: _Robot, kind: str, msg):
        if kind == 'contact':
            r.contact_seen = True
        if self.p['sync'] == 'latest':
            entry = self._latest_entry(r, kind, msg)
            if entry is not None:
                self._step_ready(r, entry)
            return
        t = stamp_ns(msg.header.stamp)
        entry = r.pending.setdefault(t, {})
        entry[kind] = msg
        if 'scan' in entry and 'odom' in entry and (
                'contact' in entry or not self._expects_contact(r)):
            for old in [k for k in r.pending if k <= t]:
                del r.pending[old]
            self._step_ready(r, entry)
        elif len(r.pending) > 20:       # stale partial steps (lost messages)
            for old in sorted(r.pending)[:-10]:
                del r.pending[old]

    def _step_ready(self, r: _Robot, entry):
        """A complete step (scan, odom, contact) for robot r."""
        if r.state == 'running':
            if r.ready is not None:     # a newer step while waiting for the others
                self._act_ready(force=True)
            r.ready = entry
            self._act_ready()
        elif r.state == 'resetting':
            r.early = entry

    def _act_ready(self, force: bool = False):
        """Act for every robot with a complete step, in one batched policy call, once all
        running robots have one (or when forced: a robot is a step ahead, or the timer)."""
        running = [r for r in self.robots if r.state == 'running']
        ready = [r for r in running if r.ready is not None]
        if not ready or (not force and len(ready) < len(running)):
            return
        acting = []
        for r in ready:
            entry, r.ready = r.ready, None
            step = self._observe(r, entry)
            if step is not None:
                acting.append((r, *step))
        if not acting:
            return
        obs = np.stack([a[1] for a in acting])
        actions, log_probs, raws = self.policy.act_batch(obs, deterministic=not self.training)
        for (r, o, distance), action, log_prob, raw in zip(acting, actions, log_probs, raws):
            if self.training and self.policy.actor is not None and \
                    self.policy.actor.kind == 'deterministic':
                raw = np.clip(raw + self.rng.normal(0, self.p['exploration_noise'], raw.shape),
                              -1.0, 1.0).astype(np.float32)
                action = raw
            r.episode.act(o, distance, raw, float(log_prob), math.nan, self.policy.version)
            v, w = action_to_command(self.task_cfg, action)
            cmd = Twist()
            cmd.linear.x, cmd.angular.z = v, w
            r.cmd_pub.publish(cmd)

    def _flush_ready(self):
        self._act_ready(force=True)

    def _observe(self, r: _Robot, entry):
        """Close the step that ends at this observation; (obs, distance) if the episode
        goes on, None if it ended."""
        scan, odom = entry['scan'], entry['odom']
        t = stamp_ns(scan.header.stamp)
        if t < r.last_stamp and r.episode.prev is None and \
                r.last_stamp - t < STALE_STEP_NS:
            return None                 # a step from before the reset, delivered after it
        if t < r.last_stamp:            # the simulator was restarted under us
            self.get_logger().warning(f'{r.ns}time went back ({r.last_stamp * 1e-9:.2f} -> '
                                      f'{t * 1e-9:.2f} s): episode aborted')
            self._finish(r, ABORTED, scan.header.stamp)
            return None
        r.last_stamp = t
        q = odom.pose.pose.orientation
        pose = (odom.pose.pose.position.x, odom.pose.pose.position.y,
                yaw_from_quaternion(q.x, q.y, q.z, q.w))
        if r.episode.prev is None and r.start is not None and math.hypot(
                pose[0] - r.start[0], pose[1] - r.start[1]) > START_TOLERANCE:
            # a step of the previous episode with the reset's stamp (the simulator stepped
            # on its lockstep timeout before the reset): the episode has not begun yet
            return None
        scan_d = {'ranges': scan.ranges, 'angle_min': scan.angle_min,
                  'angle_increment': scan.angle_increment, 'range_min': scan.range_min,
                  'range_max': scan.range_max}
        ep = r.episode
        obs, distance = ep.observe(scan_d, pose, t)
        r.trajectory.append(pose)
        if 'contact' in entry:
            contact = entry['contact'].in_contact
        else:
            contact = collided_from_scan(scan.ranges, scan.range_min,
                                         self.task_cfg.collision_distance)
        closed = ep.close_step(obs, distance, contact)
        if closed is not None:
            tr, out = closed
            if self.training:
                self._send(transition_msg(r.name or self.get_namespace(), r.sequence, tr,
                                          scan.header.stamp))
                r.sequence += 1
            if out.terminated or out.truncated:
                self._finish(r, out.outcome, scan.header.stamp)
                return None
        return obs, distance

    def _send(self, msg: Transition):
        if self.p['transition_batch'] <= 1:
            self.transition_pub.publish(msg)
            return
        self.batch.append(msg)
        if len(self.batch) >= self.p['transition_batch']:
            self._flush()

    def _flush(self):
        if self.batch:
            out = TransitionBatch(transitions=self.batch)
            out.header.stamp = self.batch[-1].header.stamp
            self.batch_pub.publish(out)
            self.batch = []

    def _finish(self, r: _Robot, outcome: int, stamp):
        self._flush()
        summary = r.episode.finish(outcome, stamp_ns(stamp), self.policy.version)
        msg = EpisodeResult()
        msg.header.stamp = stamp
        msg.robot_id = r.name or self.get_namespace()
        msg.episode_id = summary.episode_id
        msg.outcome = outcome
        msg.steps = summary.steps
        msg.episode_return = float(summary.episode_return)
        msg.path_length = float(summary.path_length)
        msg.start_goal_distance = float(summary.start_goal_distance)
        msg.sim_duration.sec = summary.duration_ns // 1_000_000_000
        msg.sim_duration.nanosec = summary.duration_ns % 1_000_000_000
        msg.policy_version = summary.policy_version
        msg.deterministic = not self.training
        msg.world_seed = int(getattr(r, 'seed', 0) or 0)
        self.result_pub.publish(msg)
        self.results.append(msg)
        self.trajectories.append((msg.world_seed, r.goal, list(r.trajectory), outcome))
        del self.trajectories[:-self.keep_trajectories]
        self.episodes_done += 1
        # Without a reset service: stop the robot (with one, the reset does that, and a
        # command now would make a lockstep simulator step). After a timeout the next
        # episode goes on at once; after the goal or a collision it needs a new goal.
        if r.reset_client is None:
            r.cmd_pub.publish(Twist())
            if outcome != EpisodeResult.OUTCOME_TIMEOUT:
                r.goal_fresh = False
                what = ('goal reached' if outcome == EpisodeResult.OUTCOME_GOAL_REACHED
                        else 'collision' if outcome == EpisodeResult.OUTCOME_COLLISION
                        else 'episode aborted')
                then = ('done (goal_source parameter)' if self.p['goal_source'] == 'parameter'
                        else 'robot stopped, waiting for a new goal')
                self.get_logger().info(f'{r.ns}{what} after {msg.steps} steps; no reset '
                                       f'service: {then}')
        r.state = 'idle'
        r.ready = None
        self._request_reset(r)

    # ---- weights ----------------------------------------------------------------------
    def _on_weights(self, msg: PolicyWeights):
        if msg.version <= self.policy.version:
            return
        try:
            self.policy.load(msg_to_bundle(msg))
        except WeightsError as exc:
            self.rejected_weights += 1
            self.get_logger().error(f'rejected policy weights v{msg.version} '
                                    f'({msg.algorithm}): {exc}; keeping v{self.policy.version}')
            return
        self.get_logger().info(f'policy v{msg.version} ({msg.algorithm}, '
                               f'{msg.gradient_steps} updates)', throttle_duration_sec=10.0)

    def flush_before_exit(self, timeout: float = 2.0):
        """Send what is batched and wait (bounded) until subscribers have the results and
        transitions: a process that exits right after publishing can lose them."""
        from rclpy.duration import Duration
        self._flush()
        for pub in (self.result_pub, self.batch_pub, self.transition_pub):
            pub.wait_for_all_acked(Duration(seconds=timeout))

    def finished(self) -> bool:
        return all(r.state == 'done' for r in self.robots)

    def abort_running(self):
        for r in self.robots:
            if r.state == 'running' and r.episode.active and r.episode.steps > 0:
                r.state = 'done'


def main(args=None):
    shutdown.init(args)
    node = None
    try:
        node = AgentNode()
        shutdown.spin(node, until=node.finished)
        node.flush_before_exit()
        node.get_logger().info(f'{node.episodes_done} episode(s) finished')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        rclpy.logging.get_logger('agent').fatal(str(exc))
        raise SystemExit(2)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
