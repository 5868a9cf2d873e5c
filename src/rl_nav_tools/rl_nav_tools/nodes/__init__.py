"""The nodes rl_nav_tools adds: recorder_node (bags), relay_node, viz_node (Foxglove)."""
