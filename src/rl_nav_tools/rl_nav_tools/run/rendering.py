"""Pictures of finished episodes: the world rebuilt from the episode's seed, the path
driven, the goal, and the robot drawn with the radius of the robot configuration."""

from __future__ import annotations

import pathlib

import numpy as np

from rl_nav_sim.environment.world import resolve_world
from rl_nav_sim.physics.robot import RobotConfig
from rl_nav_sim.render import render_episode


def render_record(world: str, seed: int, poses, goal, path,
                  radius: float = RobotConfig().radius) -> pathlib.Path:
    """A PNG of one episode at path (world: the simulator's world name or file)."""
    render_episode(resolve_world(world, seed=seed), np.asarray(poses), goal, radius,
                   path=path)
    return pathlib.Path(path)
