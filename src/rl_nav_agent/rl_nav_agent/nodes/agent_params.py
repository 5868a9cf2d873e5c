"""agent_node's parameters (config/agent.yaml must carry exactly these defaults) and the
core configs built from them."""

from __future__ import annotations

import dataclasses
import math

from rl_nav_common.param_table import Param
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import PROGRESSES, REWARDS, TaskConfig

PARAMS = [
    Param('robots', [''], "Robot namespaces served by this process ([''] = the node's own)"),
    Param('mode', 'auto', "'train' (stochastic policy, transitions published for a "
          "trainer), 'evaluate' (deterministic policy, an outcome line per episode) or "
          "'auto' (evaluate with a policy_file, else train)",
          choices=('auto', 'train', 'evaluate')),
    Param('seed', 0, 'Seed of action sampling and of training episode seeds'),
    Param('publisher_id', '', "This agent's name in its transitions (Transition.publisher_id): "
          "unique on the ROS domain and stable across restarts; '' = "
          "'<hostname><node name>', e.g. 'actor-1/agent'"),
    Param('episodes', 0, 'Stop after this many finished episodes (0 = run until stopped)',
          low=0),
    Param('episode_seeds', [0], 'Reset seeds used in order (evaluation); [0] = draw '
          'training seeds'),
    Param('use_reset', True, 'Start episodes through the simulator reset service; false: '
          'the next episode starts where the robot is (see docs/CONTRACT.md)'),
    Param('goal_source', 'auto', "Episode goals: 'auto' (the reset response, updated by "
          "goal_pose; goal_pose alone without a reset service), 'topic' (goal_pose only), "
          "'parameter' (fixed_goal), 'action' (goals of the navigate_to_goal action, "
          'rl_nav_msgs/action/NavigateToGoal: with use_reset false; docs/DEPLOY.md)',
          choices=('auto', 'topic', 'parameter', 'action')),
    Param('fixed_goal', [0.0, 0.0], "Goal x, y in the odometry frame, m, with goal_source "
          "'parameter'", length=2),
    Param('plan_lookahead', 1.5, 'When evaluating: steer toward the point this far along '
          'the last global plan (nav_msgs/Path on plan, e.g. from planner_node; docs/DEPLOY.md'
          '), shown to the policy as far off as the plan is long, instead of the goal, m; '
          'the plan must end at the goal; 0 = plans are ignored '
          '(training ignores them: rewards are for the goal)', low=0.0),
    Param('plan_timeout', 0.0, "A plan stamped more than this before the step's scan is "
          'stale: the policy steers for the goal itself again, s (0 = a plan stays in use '
          'until a newer one comes, the goal changes or the robot is 1 m off it: a lockstep '
          'simulator outruns a planner on loaded cores)', low=0.0),
    Param('plan_wait', 0.0, 'Lockstep evaluation beside an asynchronous planner (planner_node '
          'and a lockstep simulator): hold a step whose plan is not fresh (made this episode '
          'and no older than plan_timeout) for up to this many wall seconds, so that plans '
          'arrive for the step they were made at, as on a robot in real time '
          "(core/plan_wait.py), and begin no episode before a first plan has come; keep it "
          "below the simulator's lockstep_timeout; 0 = act at once (a robot, a real-time "
          'simulator)', low=0.0),
    Param('sensor_qos', 'reliable', "QoS of the scan/odom/contact subscriptions: "
          "'reliable' (lockstep simulators; loses nothing) or 'best_effort' (matches "
          'sensor-QoS publishers of other simulators and robots)',
          choices=('reliable', 'best_effort')),
    Param('cmd_vel_type', 'twist', "Message type of cmd_vel: 'twist' (geometry_msgs/Twist) "
          "or 'twist_stamped' (geometry_msgs/TwistStamped, stamped with the step's scan "
          'time and framed in the base frame odometry names, as Nav2 and many drivers take '
          'on Jazzy)', choices=('twist', 'twist_stamped')),
    Param('sync', 'stamp', "How a step's messages are matched: 'stamp' (scan, odom and "
          "contact with one stamp: lockstep simulators) or 'latest' (each scan with the "
          'newest odometry and contact within max_odom_age: drivers and free-running '
          'simulators)', choices=('stamp', 'latest')),
    Param('max_odom_age', 0.1, "With sync 'latest': odometry (or contact) stamped more than "
          'this from the scan, s, cannot complete its step', low=0.0),
    Param('warn_period', 5.0, 'Seconds between warnings of one kind about bad input (scans, '
          'odometry, weights; the others are counted and the count logged with the next)',
          low=0.0),
    Param('use_contact', 'auto', "Collision signal: 'auto' (contact topic when published, "
          "else scan), 'contact', or 'scan'", choices=('auto', 'contact', 'scan')),
    Param('sectors', 20, 'Lidar sectors in the observation', low=1),
    Param('max_range', 3.5, 'Sector distances are divided by this, m', low=1e-3),
    Param('motion_scale', ObservationConfig.motion_scale, "> 0: append each sector's "
          'closing speed (how fast what it sees came closer since the previous scan, the '
          "robot's own motion taken out by odometry) and lateral speed (how fast the small "
          'object its nearest return belongs to, a disc or a person, moves across the '
          'beam; core/motion.py), m/s / this, clipped to [-1, 1] (2 x sectors more inputs; '
          '0.5 for worlds with moving obstacles, docs/LEARNING.md; 0 = none)', low=0.0),
    Param('trail_radius', ObservationConfig.trail_radius, '> 0: append where the robot '
          'has been this episode, by its odometry: for 8 bearings the share of its past '
          'path within this distance, m, and how long it has stayed where it is '
          '(core/trail.py; 9 more inputs; 2.0 with progress path for mazes and offices, '
          'docs/LEARNING.md; 0 = none)', low=0.0),
    Param('passage_radius', ObservationConfig.passage_radius, 'Append, for each sector, '
          'the farthest a disc of this radius (the footprint plus a margin, m) could drive '
          'straight along a heading inside it, / max_range: gaps that min-pooling closes '
          '(sectors more inputs; 0 = none)', low=0.0),
    Param('goal_tolerance', 0.3, 'Goal reached within this distance, m', low=0.0),
    Param('reward', 'dense', "Reward: 'dense' (+1 per m of progress toward the goal, +10 "
          "at the goal, -10 for a collision, -0.01 a step) or 'sparse' (0 at the goal, -1 a "
          'step, -100 for a collision: for HER; core/task.py)', choices=REWARDS),
    Param('progress', TaskConfig.progress, "The reward's progress: 'straight' (the "
          "straight distance to the goal) or 'path' (the shortest path's length on the "
          "simulator's map, subscribed on map; training only, the policy's inputs stay "
          "mapless; the dense reward; core/task.py)", choices=PROGRESSES),
    Param('max_steps', 400, 'Steps before an episode is truncated', low=1),
    Param('collision_distance', 0.2, 'Scan fallback: a range below this is a collision, m',
          low=0.0),
    Param('max_linear_velocity', 0.5, 'v at action +1, m/s'),
    Param('max_angular_velocity', 2.0, '|w| at action +-1, rad/s', low=0.0),
    Param('shield_radius', 0.0, 'Safety shield: forward speed is cut so that a disc of '
          'this radius (the footprint plus a margin, m) around the scan origin stops short '
          'of every scan point, braking at 2.5 m/s^2 after one 0.1 s control step; 0 = off '
          '(the policy acts unfiltered)', low=0.0),
    Param('evasion_horizon', 0.0, 'Evasion: the command is rolled out this long (s) '
          'against the objects the scan shows moving, at their present velocities, and one '
          'that would come within 0.23 m of one is turned into the nearest command of a fan '
          'that keeps clear of them and of the walls (core/evasion.py); 0 = off',
          low=0.0, high=10.0),
    Param('rotate_to_plan', 0.0, 'Rotation shim: while the policy steers along a plan, a '
          'steering point more than this (rad) off the heading turns the robot in place '
          'towards it at max_angular_velocity, until within half of it, before evasion and '
          'the shield (core/rotation_shim.py, as Nav2\'s RotationShimController); 0 = off',
          low=0.0, high=math.pi),
    Param('footprint_margin', 0.0, "How much the robot's footprint radius exceeds the one "
          'the policy was trained for, m: the policy sees every scan range this much '
          'shorter (docs/ROBUSTNESS.md; 0 = as trained)', low=0.0, high=1.0),
    Param('transition_queue_depth', 1000, 'Messages each transition and result publisher '
          'keeps for a trainer that has not acknowledged them (a slow or broken link); older '
          'ones are dropped and the trainer counts them as lost', low=1),
    Param('transition_readers', 1, 'Subscribers that must have matched a transition or '
          'result topic before what the agent holds for it is sent (the topics are '
          'volatile): 2 when a trainer and a recorder must both get every transition, '
          'whichever matches first', low=1),
    Param('exploration_noise', 0.1, 'Gaussian action noise std for deterministic actors '
          '(TD3, DDPG) when training', low=0.0),
    Param('policy_file', '', "A trained policy (.npz, e.g. the shipped policies/*.npz) to "
          "act with from the start; policy_weights are then not subscribed ('' = wait "
          'for a trainer)'),
]


def _named(config, p: dict) -> dict:
    """The fields of a config dataclass that this table declares, from their parameters (the
    others keep the dataclass's default: constants of the observation and the task)."""
    return {f.name: p[f.name] for f in dataclasses.fields(config) if f.name in p}


def observation_config(p: dict) -> ObservationConfig:
    return ObservationConfig(**_named(ObservationConfig, p))


def task_config(p: dict) -> TaskConfig:
    """The task of these parameter values; the reward's weights are those of its kind
    (TaskConfig.of_reward)."""
    return TaskConfig.of_reward(**_named(TaskConfig, p))
