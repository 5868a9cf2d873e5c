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

from nav_msgs.msg import Odometry

from rl_nav_common.node_main import run
from rl_nav_sim.kinematic.ray_lidar import RayLidarConfig
from rl_nav_sim.kinematic.simulator import arc
from rl_nav_sim.nodes.kinematic_node import KinematicSimNode

FAULTS = ('range_lie', 'no_watchdog', 'tunnels', 'yaw_flipped', 'odom_offset')
OFFSET_NS = 3_000_000


class BrokenSim(KinematicSimNode):
    def __init__(self, faults):
        self.yaw_flipped = 'yaw_flipped' in faults     # used from the first publish on
        self.odom_offset = 'odom_offset' in faults
        super().__init__()
        if 'range_lie' in faults:
            self.sim.lidar_cfg = RayLidarConfig(range_max=2.0)   # what the messages claim
            for r in self.robots:
                r.msgs = None                   # rebuilt with the claimed range_max
        if 'no_watchdog' in faults:
            self.cmd_timeout_ns = 10 ** 18
        if 'tunnels' in faults:
            self.sim._move = lambda pose, v, w, dt, circles: (arc(pose, v, w, dt), False)
        self.get_logger().warning(f'broken on purpose: {sorted(faults)}')

    def _publisher(self, msg_type, topic, qos):
        pub = super()._publisher(msg_type, topic, qos)
        return _Falsified(pub, self) if msg_type is Odometry else pub


class _Falsified:
    """The odometry publisher, with the yaw or the stamp made wrong on the way out."""

    def __init__(self, pub, sim: BrokenSim):
        self.pub, self.sim = pub, sim

    def publish(self, odom: Odometry):
        if self.sim.yaw_flipped:
            odom.pose.pose.orientation.z *= -1.0
        if self.sim.odom_offset:
            stamp = odom.header.stamp
            t = stamp.sec * 1_000_000_000 + stamp.nanosec - OFFSET_NS
            odom.header.stamp.sec, odom.header.stamp.nanosec = divmod(max(t, 0), 1_000_000_000)
        self.pub.publish(odom)


def main():
    faults = set(sys.argv[1].split(',')) if len(sys.argv) > 1 and sys.argv[1] != '--ros-args' \
        else set()
    unknown = faults - set(FAULTS)
    if unknown:
        raise SystemExit(f'unknown fault(s) {sorted(unknown)}; choose from {FAULTS}')
    run(lambda: BrokenSim(faults), 'broken_sim', sys.argv)


if __name__ == '__main__':
    main()
