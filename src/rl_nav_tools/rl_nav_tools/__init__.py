"""rl_nav_tools: recording, evaluation, the demo and process tools around rl_nav."""
