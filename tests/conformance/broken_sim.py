"""A deliberately broken simulator, to show that the conformance suite catches faults:
kinematic_sim with the faults named on the command line (comma-separated) switched in.

    python tests/conformance/broken_sim.py range_lie,no_watchdog,tunnels [--ros-args ...]

range_lie    scans claim range_max 2 m but carry returns up to 6 m
no_watchdog  the last command is executed forever
tunnels      no collisions: the robot drives through walls
yaw_flipped  odometry reports the yaw with the wrong sign (clockwise positive)
odom_offset  odometry stamped 3 ms before its scan (a driver with its own timing): breaks
             the contract's one-stamp-per-step rule, which agent_node's sync:=latest allows
"""

import sys

from rl_nav_sim import shutdown
from rl_nav_sim.kinematic import arc
from rl_nav_sim.kinematic_node import KinematicSimNode
from rl_nav_sim.ray_lidar import RayLidarConfig

FAULTS = ('range_lie', 'no_watchdog', 'tunnels', 'yaw_flipped', 'odom_offset')
OFFSET_NS = 3_000_000


class BrokenSim(KinematicSimNode):
    def __init__(self, faults):
        self.yaw_flipped = 'yaw_flipped' in faults     # used from the first publish on
        self.odom_offset = 'odom_offset' in faults
        super().__init__()
        if 'range_lie' in faults:
            self.sim.lidar_cfg = RayLidarConfig(range_max=2.0)   # what the messages claim
        if 'no_watchdog' in faults:
            self.cmd_timeout_ns = 10 ** 18
        if 'tunnels' in faults:
            self.sim._move = lambda pose, v, w, dt, circles: (arc(pose, v, w, dt), False)
        self.get_logger().warning(f'broken on purpose: {sorted(faults)}')

    def _odometry(self, obs, stamp):
        odom = super()._odometry(obs, stamp)
        if self.yaw_flipped:
            odom.pose.pose.orientation.z *= -1.0
        if self.odom_offset:
            t = stamp.sec * 1_000_000_000 + stamp.nanosec - OFFSET_NS
            odom.header.stamp.sec, odom.header.stamp.nanosec = divmod(max(t, 0), 1_000_000_000)
        return odom


def main():
    faults = set(sys.argv[1].split(',')) if len(sys.argv) > 1 and sys.argv[1] != '--ros-args' \
        else set()
    unknown = faults - set(FAULTS)
    if unknown:
        raise SystemExit(f'unknown fault(s) {sorted(unknown)}; choose from {FAULTS}')
    shutdown.run(lambda: BrokenSim(faults), 'broken_sim', sys.argv)


if __name__ == '__main__':
    main()
