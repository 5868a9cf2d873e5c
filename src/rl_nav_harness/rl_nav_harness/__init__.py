"""rl_nav_harness: reliability and test harnesses around the rl_nav nodes (a robot does not
need them)."""
