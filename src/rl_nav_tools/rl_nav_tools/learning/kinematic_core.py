"""kinematic_sim's core (rl_nav_sim/kinematic/) behind the interface NavTask steps the
pymunk core through, so that the in-process task, its evaluations and the robustness
table run in either simulator (one robot):

    core = KinematicCore('maze', seed=0)
    core.reset(0, seed=1000000); o = core.step(np.array([[0.3, 0.0]]))
    o.scans[0], o.poses[0], o.contact[0], core.world_of(0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rl_nav_sim.kinematic.ray_lidar import RayLidarConfig
from rl_nav_sim.kinematic.simulator import KinematicConfig, KinematicSim


@dataclass
class CoreObservation:
    time: float
    scans: list
    poses: np.ndarray        # (1, 3)
    twists: np.ndarray       # (1, 2)
    contact: np.ndarray      # (1,) bool


class KinematicCore:
    def __init__(self, world: str = 'random_obstacles', n_robots: int = 1, seed: int = 0,
                 config: KinematicConfig = KinematicConfig(),
                 lidar: RayLidarConfig = RayLidarConfig()):
        if n_robots != 1:
            raise ValueError(f'the kinematic core simulates one robot, not {n_robots}')
        self.sim = KinematicSim(world, config, lidar, seed=seed)
        self.lidar_cfg = lidar
        self.config = self.robot_cfg = config     # control_period; robot_cfg.radius

    def reset(self, i: int, seed: int | None = None):
        return self.sim.reset(seed=seed)

    def world_of(self, i: int):
        return self.sim.world

    def moving_circles(self, i: int) -> np.ndarray:
        return self.sim.moving_circles()

    def step(self, commands, duration: float | None = None) -> CoreObservation:
        c = np.asarray(commands, float).reshape(1, 2)
        return self._wrap(self.sim.step(float(c[0, 0]), float(c[0, 1]), duration))

    def observe(self) -> CoreObservation:
        return self._wrap(self.sim.observe())

    @staticmethod
    def _wrap(o) -> CoreObservation:
        return CoreObservation(o.time, [o.scan], np.array([o.pose], float),
                               np.array([o.twist], float), np.array([o.contact]))
