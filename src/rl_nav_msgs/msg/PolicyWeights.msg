# A complete policy, published by the trainer (RELIABLE + TRANSIENT_LOCAL, depth 1) and
# swapped in by agents when version is newer than theirs.

std_msgs/Header header       # stamp: sim time at publication (use_sim_time)
uint32 version               # increases by 1 per publication; 0 = untrained initial policy
string algorithm             # "sac", "td3", "ddpg", "ppo", "a2c", "reinforce"
string network               # JSON: architecture (layer sizes, activation, action squashing,
                             # observation layout); the agent refuses weights it cannot build
uint32 observation_dim       # length of the observation vector the policy expects
string observation_layout    # Transition.observation_layout of the data it learned from
                             # (empty: unknown); agents refuse weights of another layout
string trainer_id            # which trainer: "<hostname><node name>"; an agent follows one
uint32 action_dim            # length of the action vector it produces
uint64 gradient_steps        # trainer updates done when these weights were taken
uint64 env_steps             # transitions consumed by the trainer at that time

Tensor[] tensors             # the policy's parameters (actor only; critics stay in the trainer)

# Running observation normalisation: obs_n = clip((obs - mean) / sqrt(var + 1e-8), +-clip).
# All three empty when the policy uses no normalisation.
float32[] observation_mean   # per-dimension mean, len == observation_dim or 0
float32[] observation_var    # per-dimension variance, len == observation_dim or 0
float32 observation_clip     # clip bound after normalisation (ignored when no normalisation)
