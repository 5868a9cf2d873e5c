# Defaults of every trainer_node parameter (--ros-args --params-file config/trainer.yaml);
# tests/agent/test_config_files.py keeps them equal to the node's table.
/**:
  ros__parameters:
    algorithm: "sac"
    run_dir: "runs/default"
    resume: true
    seed: 0
    buffer_size: 300000
    learning_starts: 2000
    updates_per_step: 1.0
    batch_size: 256
    hidden: [256, 256]
    gamma: 0.99
    n_step: 5
    tau: 0.005
    learning_rate: 0.0003
    policy_delay: 1
    crossq: false
    quantiles: 0
    quantiles_dropped: 2
    n_steps: 2048
    epochs: 10
    minibatch_size: 64
    max_kl: 0.01
    cg_damping: 0.1
    qprop_eta: "conservative"
    q_updates: 500
    q_learning_rate: 0.001
    her: false
    her_k: 4
    goal_tolerance: 0.3
    progress_weight: 1.0
    goal_reward: 10.0
    collision_penalty: 10.0
    step_cost: 0.01
    reward: "dense"
    sectors: 20
    max_goal_distance: 10.0
    publish_every: 200
    checkpoint_every: 2000
    checkpoint_period: 60.0
    stats_period: 2.0
    max_intake_lag: 5.0
    max_updates_per_tick: 4
    warm_start_bags: [""]
    demonstration_bags: [""]
    demo_fraction: 0.25
    bc_weight: 0.0
    bc_updates: 20000
    policy_averaging: 0.0
    torch_threads: 1
    warn_period: 5.0
    queue_depth: 1000
    max_batch_transitions: 4096
    max_batch_bytes: 8000000
    tensorboard: true
