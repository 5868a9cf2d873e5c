# Defaults of every sim_node parameter (ros2 run rl_nav_sim sim_node --ros-args
# --params-file config/sim.yaml). tests/test_sim_params.py keeps them equal to the node.
/**:
  ros__parameters:
    world: "random_obstacles"
    seed: 0
    n_robots: 1
    robot_prefix: "robot_"
    shared_arena: false
    start_clearance: 0.35
    min_start_goal_distance: 2.0
    max_start_goal_distance: 1000000000.0
    mode: "lockstep"
    control_period: 0.1
    substeps: 2
    real_time_factor: 1.0
    lockstep_timeout: 0.5
    cmd_timeout: 0.5
    warn_period: 5.0
    cmd_vel_type: "twist"
    robot_radius: 0.18
    wheel_base: 0.16
    max_linear_velocity: 0.5
    max_angular_velocity: 2.0
    max_wheel_speed: 0.7
    max_linear_acceleration: 2.5
    max_angular_acceleration: 10.0
    lidar_beams: 360
    lidar_fov: 6.283185307179586
    lidar_range_min: 0.12
    lidar_range_max: 3.5
    lidar_noise_std: 0.0
    publish_map: true
    map_resolution: 0.05
    lidar_noise_fraction: 0.0
    lidar_dropout: 0.0
    lidar_yaw_error: 0.0
    lidar_offset_error: [0.0, 0.0]
    command_latency: 0
    period_jitter: 0.0
    odom_lag: 0
    acceleration_limit: 0.0
    wheel_slip: 0.0
    odom_drift_heading: 0.0
    odom_drift_scale: 0.0
    randomise_perturbations: false
    odom_frame: "odom"
    base_frame: "base_link"
    laser_frame: "laser"
    publish_tf: true
