"""rl_nav_common: node plumbing shared by every rl_nav package (no torch, no pymunk)."""
