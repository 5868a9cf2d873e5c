"""agent_node's parameters (config/agent.yaml must carry exactly these defaults) and the
core configs built from them."""

from __future__ import annotations

from rl_nav_common.param_table import Param
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import REWARDS, TaskConfig

PARAMS = [
    Param('robots', [''], "Robot namespaces served by this process ([''] = the node's own)"),
    Param('mode', 'train', "'train' (stochastic policy, transitions published) or "
          "'evaluate' (deterministic policy)", choices=('train', 'evaluate')),
    Param('seed', 0, 'Seed of action sampling and of training episode seeds'),
    Param('inference', 'numpy', "The policy's forward pass: 'numpy' (core/numpy_actor.py; "
          "the node never imports torch) or 'torch' (the actor as a torch module)",
          choices=('numpy', 'torch')),
    Param('publisher_id', '', "This agent's name in its transitions (Transition.publisher_id): "
          "unique on the ROS domain and stable across restarts; '' = "
          "'<hostname><node name>', e.g. 'actor-1/agent'"),
    Param('episodes', 0, 'Stop after this many finished episodes (0 = run until stopped)',
          low=0),
    Param('episode_seeds', [0], 'Reset seeds used in order (evaluation); [0] = draw '
          'training seeds'),
    Param('replay_failed', 0.0, 'Training: probability that an episode replays the seed '
          'of a failed training episode (collision or timeout) instead of a fresh one, until '
          'it is solved or replayed replay_max times (core/seed_replay.py); 0 = off',
          low=0.0, high=1.0),
    Param('replay_pool', 100, 'replay_failed: failed seeds kept (the oldest leave first)',
          low=1),
    Param('replay_max', 4, 'replay_failed: replays of one seed before it is given up on',
          low=1),
    Param('use_reset', True, 'Start episodes through the simulator reset service; false: '
          'the next episode starts where the robot is (see docs/CONTRACT.md)'),
    Param('goal_source', 'auto', "Episode goals: 'auto' (the reset response, updated by "
          "goal_pose; goal_pose alone without a reset service), 'topic' (goal_pose only), "
          "'parameter' (fixed_goal)", choices=('auto', 'topic', 'parameter')),
    Param('fixed_goal', [0.0, 0.0], "Goal x, y in the odometry frame, m, with goal_source "
          "'parameter'", length=2),
    Param('sensor_qos', 'reliable', "QoS of the scan/odom/contact subscriptions: "
          "'reliable' (lockstep simulators; loses nothing) or 'best_effort' (matches "
          'sensor-QoS publishers of other simulators and robots)',
          choices=('reliable', 'best_effort')),
    Param('sync', 'stamp', "How a step's messages are matched: 'stamp' (scan, odom and "
          "contact with one stamp: lockstep simulators) or 'latest' (each scan with the "
          'newest odometry and contact within max_odom_age: drivers and free-running '
          'simulators)', choices=('stamp', 'latest')),
    Param('max_odom_age', 0.1, "With sync 'latest': odometry (or contact) stamped more than "
          'this from the scan, s, cannot complete its step', low=0.0),
    Param('warn_period', 5.0, 'Seconds between warnings of one kind about bad input (scans, '
          'odometry, weights; the others are counted and the count logged with the next)',
          low=0.0),
    Param('max_pending_steps', 20, "With sync 'stamp': partial steps (a scan without its "
          'odometry, or the reverse) kept waiting for their other half; a cap: beyond it the '
          'oldest are dropped', low=2),
    Param('use_contact', 'auto', "Collision signal: 'auto' (contact topic when published, "
          "else scan), 'contact', or 'scan'", choices=('auto', 'contact', 'scan')),
    Param('sectors', 20, 'Lidar sectors in the observation', low=1),
    Param('sector_fov', ObservationConfig.fov, 'Arc covered by the sectors, centred '
          'ahead, rad (the front 270 degrees; 2 pi = the full circle)', low=1e-3),
    Param('max_range', 3.5, 'Sector distances are divided by this, m', low=1e-3),
    Param('max_goal_distance', 10.0, 'Goal distances are divided by this, m', low=1e-3),
    Param('time_feature', False, 'Append the episode\'s elapsed steps / max_steps to the '
          'observation (one more input: policies of the other layout are refused)'),
    Param('scan_history', 0, "Append the sectors of this many previous steps to the "
          "observation, the newest first (sectors more inputs each; 0 = none)", low=0),
    Param('stall_feature', False, 'Append the steps since the goal distance last fell '
          'below its episode minimum by stall_margin, / max_steps (one more input)'),
    Param('sector_encoding', 'linear', "Sector distances as the policy reads them: 'linear' "
          "(d / max_range) or 'log' (log(d / 0.05 m) / log(max_range / 0.05 m): more "
          'resolution close to obstacles)', choices=('linear', 'log')),
    Param('passage_radius', ObservationConfig.passage_radius, 'Append, for each sector, '
          'the farthest a disc of this radius (the footprint plus a margin, m) could drive '
          'straight along a heading inside it, / max_range: gaps that min-pooling closes '
          '(sectors more inputs; 0 = none)', low=0.0),
    Param('stall_margin', 0.1, 'stall_feature: a new closest approach to the goal must beat '
          'the previous one by this, m', low=0.0),
    Param('goal_tolerance', 0.3, 'Goal reached within this distance, m', low=0.0),
    Param('progress_weight', 1.0, 'Reward per m of progress toward the goal'),
    Param('goal_reward', 10.0, 'Reward for reaching the goal'),
    Param('collision_penalty', 10.0, 'Penalty for a collision'),
    Param('step_cost', 0.01, 'Penalty per step'),
    Param('reward', 'dense', "Reward: 'dense' (progress, goal reward, collision penalty, "
          "step cost) or 'sparse' (0 at the goal, -1 otherwise, collision penalty kept: "
          'for HER)', choices=REWARDS),
    Param('max_steps', 400, 'Steps before an episode is truncated', low=1),
    Param('collision_distance', 0.2, 'Scan fallback: a range below this is a collision, m',
          low=0.0),
    Param('max_linear_velocity', 0.5, 'v at action +1, m/s'),
    Param('min_linear_velocity', 0.0, 'v at action -1, m/s'),
    Param('max_angular_velocity', 2.0, '|w| at action +-1, rad/s', low=0.0),
    Param('proximity_penalty', 0.0, 'Penalty per step at zero clearance, falling linearly '
          'to 0 at proximity_distance (clearance: the closest lidar sector); 0 = off',
          low=0.0),
    Param('proximity_distance', 0.35, 'Clearance from which proximity_penalty applies, m',
          low=1e-3),
    Param('shield_radius', 0.0, 'Safety shield: forward speed is cut so that a disc of '
          'this radius (the footprint plus a margin, m) around the scan origin stops short '
          'of every scan point; 0 = off (the policy acts unfiltered)', low=0.0),
    Param('shield_deceleration', 2.5, 'Braking the shield assumes, m/s^2', low=1e-3),
    Param('shield_reaction_time', 0.1, 'Seconds the shield assumes pass before braking '
          '(one control step)', low=0.0),
    Param('shield_penalty', 0.0, 'Reward penalty per step times the share of forward '
          'speed the shield cut (so that learning sees what the shield prevents)', low=0.0),
    Param('transition_batch', 16, 'Transitions per TransitionBatch on transition_batches '
          '(sent when full, at episode ends and every 0.5 s); 1 = single Transition '
          'messages on transitions', low=1),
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


def observation_config(p: dict) -> ObservationConfig:
    return ObservationConfig(p['sectors'], p['max_range'], p['max_goal_distance'],
                             p['sector_fov'], p['time_feature'], p['scan_history'],
                             p['stall_feature'], p['stall_margin'], p['sector_encoding'],
                             p['passage_radius'])


def task_config(p: dict) -> TaskConfig:
    return TaskConfig(p['goal_tolerance'], p['progress_weight'], p['goal_reward'],
                      p['collision_penalty'], p['step_cost'], p['max_steps'],
                      p['collision_distance'], p['max_linear_velocity'],
                      p['min_linear_velocity'], p['max_angular_velocity'],
                      p['proximity_penalty'], p['proximity_distance'], p['reward'],
                      p['shield_radius'], p['shield_deceleration'],
                      p['shield_reaction_time'], p['shield_penalty'])
