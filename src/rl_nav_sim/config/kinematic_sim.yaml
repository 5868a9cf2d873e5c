# Defaults of every kinematic_sim parameter (ros2 run rl_nav_sim kinematic_sim --ros-args
# --params-file config/kinematic_sim.yaml). src/rl_nav_sim/test/test_kinematic.py keeps them equal to the node.
/**:
  ros__parameters:
    world: "random_obstacles"
    seed: 0
    start_clearance: 0.35
    min_start_goal_distance: 2.0
    max_start_goal_distance: 1000000000.0
    mode: "lockstep"
    control_period: 0.1
    real_time_factor: 1.0
    lockstep_timeout: 0.5
    cmd_timeout: 0.5
    warn_period: 5.0
    robot_radius: 0.18
    max_linear_velocity: 0.5
    max_angular_velocity: 2.0
    velocity_time_constant: 0.05
    max_move: 0.02
    lidar_beams: 216
    lidar_fov: 4.71238898038469
    lidar_range_min: 0.05
    lidar_range_max: 6.0
    lidar_noise_std: 0.01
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
    lidar_x_offset: 0.0
    sensor_qos: "reliable"
    cmd_vel_type: "twist"
    publish_contact: false
    odom_frame: "odom"
    base_frame: "base_footprint"
    laser_frame: "base_scan"
