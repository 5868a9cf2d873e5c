# Defaults of every agent_node parameter (--ros-args --params-file config/agent.yaml);
# src/rl_nav_agent/test/test_config_files.py keeps them equal to the node's table.
/**:
  ros__parameters:
    robots: [""]
    mode: "auto"
    seed: 0
    publisher_id: ""
    episodes: 0
    episode_seeds: [0]
    use_reset: true
    goal_source: "auto"
    fixed_goal: [0.0, 0.0]
    plan_lookahead: 1.5
    plan_timeout: 0.0
    plan_wait: 0.0
    sensor_qos: "reliable"
    cmd_vel_type: "twist"
    sync: "stamp"
    max_odom_age: 0.1
    warn_period: 5.0
    use_contact: "auto"
    sectors: 20
    max_range: 3.5
    motion_scale: 0.0
    trail_radius: 0.0
    passage_radius: 0.2
    goal_tolerance: 0.3
    reward: "dense"
    progress: "straight"
    max_steps: 400
    collision_distance: 0.2
    max_linear_velocity: 0.5
    max_angular_velocity: 2.0
    shield_radius: 0.0
    evasion_horizon: 0.0
    rotate_to_plan: 0.0
    footprint_margin: 0.0
    transition_queue_depth: 1000
    transition_readers: 1
    exploration_noise: 0.1
    policy_file: ""
