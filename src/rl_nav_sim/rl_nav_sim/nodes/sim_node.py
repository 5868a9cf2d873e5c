"""sim_node: the pymunk simulator core behind the rl_nav simulator contract.

The reference simulator of rl_nav: up to 64 robots stepped together (n_robots; with more
than one, each under <robot_prefix><i>/ with prefixed frames), one world each or one shared
arena, contact reported every step. Topics, stepping and reset: sim_base.py.
"""

from __future__ import annotations

from rl_nav_common.node_main import run
from rl_nav_sim.nodes import sim_params as P
from rl_nav_sim.nodes.sim_base import SimNodeBase
from rl_nav_sim.physics.simulator import Simulator


class SimNode(SimNodeBase):
    def __init__(self):
        super().__init__('sim', P.PARAMS)

    def make_core(self, v: dict) -> Simulator:
        return Simulator(v['world'], v['n_robots'], P.robot_config(v), P.lidar_config(v),
                         P.sim_config(v), seed=v['seed'])

    def robot_count(self) -> int:
        return self.v['n_robots']

    def step_core(self, commands, duration=None):
        return self.sim.step(commands, duration)

    def reset_core(self, index: int, **request):
        return self.sim.reset(index, **request)

    def robot_state(self, obs, i: int):
        return (obs.scans[i], obs.poses[i].tolist(), obs.twists[i].tolist(),
                (obs.contact[i], obs.contact_count[i], obs.clearance[i]), obs.goals[i])

    def world_of(self, i: int):
        return self.sim.world_of(i)

    def describe(self) -> str:
        v = self.v
        return (f"simulating {v['n_robots']} robot(s) in '{v['world']}' ({v['mode']}, "
                f"{v['control_period']} s/step, {v['lidar_beams']} beams)")


def main(args=None):
    run(SimNode, 'sim', args)


if __name__ == '__main__':
    main()
