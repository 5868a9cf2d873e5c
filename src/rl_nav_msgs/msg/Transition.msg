# One environment step (s, a, r, s') published by an agent for a learner.
# Observations and actions are in the policy's own spaces (see rl_nav_agent's observation
# and action modules); their layout is fixed by PolicyWeights.network.

std_msgs/Header header     # stamp: sim time (/clock) at which next_observation was taken;
                           # frame_id: unused (empty)
string robot_id            # which robot produced it (its namespace, e.g. "robot_0")
string publisher_id        # which agent process sent it: unique on the ROS domain, stable
                           # across restarts (default "<hostname><node name>", e.g.
                           # "actor-1/agent"); sequence counts per (publisher_id, robot_id).
                           # Empty in bags from before this field: robot_id alone then
uint64 episode_id          # episode counter of this robot, from 0, incremented at each reset
uint32 step                # index of this step within the episode, from 0
uint64 sequence            # per (publisher, robot) message counter, +1 per message, from 0;
                           # a jump tells the subscriber that messages were lost

string observation_layout  # ObservationConfig.layout of the agent, e.g. "s20r3.5g10f6.2832t0"
                           # (empty: unknown); the trainer keeps one layout per run
string reward_layout       # TaskConfig.reward_layout of the agent, e.g.
                           # "dense:t0.3p1g10c10s0.01" (empty: unknown): HER relabels with it
float32[] observation      # s_t, unitless (normalised features)
float32[] action           # a_t in the policy's action space, each component in [-1, 1]
float32 reward             # r_{t+1}, unitless
float32[] next_observation # s_{t+1}; when terminated or truncated, the final observation
bool terminated            # episode ended by the task (goal reached, collision): no bootstrap
bool truncated             # episode cut by a limit (time limit, reset, abort): bootstrap

uint32 policy_version      # PolicyWeights.version of the policy that chose a_t (0 = initial)
float32 log_prob           # log pi(a_t | s_t) under that policy, in nats (NaN if not computed)
float32 value              # V(s_t) estimated by that policy's critic (NaN if none)
# For hindsight relabelling (HER), in the odometry frame of the robot's odom topic:
float32[3] pose            # x (m), y (m), yaw (rad) of the robot when observation was taken
float32[3] next_pose       # the same when next_observation was taken
float32[2] goal            # x, y (m) of the episode's goal
