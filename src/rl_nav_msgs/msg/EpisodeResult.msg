# The outcome of one finished episode, published once by the agent at episode end.

uint8 OUTCOME_GOAL_REACHED = 0   # robot within the goal tolerance
uint8 OUTCOME_COLLISION = 1      # contact with an obstacle or wall
uint8 OUTCOME_TIMEOUT = 2        # step limit reached (truncation)
uint8 OUTCOME_ABORTED = 3        # ended from outside (reset by someone else, sim restart, ...)

std_msgs/Header header           # stamp: sim time at episode end
string robot_id                  # robot namespace, as in Transition.robot_id
uint64 episode_id                # as in Transition.episode_id
uint8 outcome                    # one of OUTCOME_*
uint32 steps                     # control steps taken in the episode
float32 episode_return           # undiscounted sum of rewards, unitless
float32 path_length              # distance driven, m (integrated from odometry)
float32 start_goal_distance      # straight-line start->goal distance, m (for SPL)
builtin_interfaces/Duration sim_duration   # sim time from reset to end
uint32 policy_version            # version of the policy that acted (latest, if it changed)
bool deterministic               # true when evaluating (mean action), false when exploring
uint64 world_seed                # seed the episode was generated from (0 if unknown)
