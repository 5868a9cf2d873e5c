"""rl_nav_sim: a fast 2D simulator of differential-drive robots with lidar."""
