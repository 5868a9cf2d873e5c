"""rl_nav_agent: online deep-RL navigation over ROS 2 topics."""
