"""kinematic_sim: the kinematic simulator core (kinematic/) behind the simulator contract.

One robot per process, under the node's namespace (`--ros-args -r __ns:=/robot_0`); for
several robots stepped together use sim_node's n_robots. The contact topic is optional
(publish_contact), scan and odometry may be best-effort (sensor_qos). Topics, stepping and
reset: sim_base.py.
"""

from __future__ import annotations

import math

import numpy as np

from rl_nav_common.node_main import run
from rl_nav_sim.kinematic.simulator import KinematicSim
from rl_nav_sim.nodes import kinematic_params as KP
from rl_nav_sim.nodes.sim_base import SimNodeBase


class KinematicSimNode(SimNodeBase):
    def __init__(self):
        super().__init__('kinematic_sim', KP.PARAMS)

    @property
    def contact_topic(self) -> bool:
        return self.v['publish_contact']

    def make_core(self, v: dict) -> KinematicSim:
        return KinematicSim(v['world'], KP.kinematic_config(v), KP.lidar_config(v),
                            seed=v['seed'])

    def step_core(self, commands: np.ndarray, duration=None):
        return self.sim.step(float(commands[0, 0]), float(commands[0, 1]), duration)

    def reset_core(self, index: int, **request):
        return self.sim.reset(**request)

    def world_of(self, i: int):
        return self.sim.world

    def robot_state(self, obs, i: int):
        clearance = 0.0
        if self.v['publish_contact']:
            clearance = max(float(self.sim.clearance([obs.pose[:2]])[0])
                            - self.sim.config.radius, 0.0)
        return obs.scan, obs.pose, obs.twist, (obs.contact, 0, clearance), obs.goal

    def describe(self) -> str:
        v, lc = self.v, self.sim.lidar_cfg
        return (f"kinematic simulator in '{v['world']}' ({v['mode']}, {v['control_period']} "
                f's/step); lidar {lc.beams} beams over {math.degrees(lc.fov):.0f} deg, '
                f"{lc.range_min}-{lc.range_max} m; contact topic "
                f"{'on' if v['publish_contact'] else 'off'}")


def main(args=None):
    run(KinematicSimNode, 'kinematic_sim', args)


if __name__ == '__main__':
    main()
