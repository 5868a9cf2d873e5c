# Defaults of every trainer_node parameter (--ros-args --params-file config/trainer.yaml);
# src/rl_nav_agent/test/test_config_files.py keeps them equal to the node's table.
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
    n_steps: 2048
    epochs: 10
    minibatch_size: 64
    max_kl: 0.01
    qprop_eta: "conservative"
    q_updates: 500
    her: false
    normalize_observations: false
    publish_every: 200
    checkpoint_every: 2000
    checkpoint_period: 60.0
    stats_period: 2.0
    max_intake_lag: 5.0
    warm_start_bags: [""]
    demonstration_bags: [""]
    demo_fraction: 0.5
    torch_threads: 1
    warn_period: 5.0
    queue_depth: 1000
    tensorboard: true
