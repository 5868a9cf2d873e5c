# Learner progress, published by the trainer after each logging interval.

std_msgs/Header header           # stamp: sim time (use_sim_time)
string algorithm                 # as in PolicyWeights.algorithm
uint32 policy_version            # latest published PolicyWeights.version
uint64 gradient_steps            # total gradient updates
uint64 env_steps                 # total transitions received
uint64 transitions_lost          # total gaps detected in Transition.sequence
uint64 transitions_dropped       # received but unused (stale policy version for on-policy)
uint64 batches_dropped           # TransitionBatches over max_batch_bytes, dropped unread
uint64 buffer_size               # transitions held in the replay / rollout buffer
uint64 episodes                  # EpisodeResults seen
float32 success_rate             # goal-reached fraction over the last window of episodes
float32 collision_rate           # collision fraction over that window
float32 mean_return              # mean episode return over that window
float64 updates_per_second       # gradient updates per wall-clock second, last interval

# Per publisher (Transition.publisher_id, or robot_id where that is empty), same order:
string[] publishers              # every publisher heard from since the trainer started
uint64[] publisher_transitions   # transitions received from each
uint64[] publisher_lost          # gaps in each one's sequences
float64[] publisher_last_seen    # wall seconds since each one's last transition

string[] loss_names              # algorithm-specific scalars, e.g. "critic_loss", "alpha"
float32[] loss_values            # values, same length and order as loss_names
