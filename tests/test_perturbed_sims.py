"""Both simulator nodes with perturbation parameters set, over DDS: a command sent after
the reset moves the robot only command_latency steps later, dropped beams arrive as NaN,
+inf or 0, odometry reports more distance than the robot drives, and the node says what it
perturbs."""

import numpy as np
import pytest
from geometry_msgs.msg import Pose2D
from rosharness import wait_for
from simclient import SimClient, stamp_ns

pytestmark = pytest.mark.ros
PERTURBED = ['-p', 'world:=empty_room', '-p', 'command_latency:=2', '-p', 'lidar_dropout:=0.3',
             '-p', 'odom_drift_scale:=0.2']


@pytest.mark.parametrize('node', ['sim_node', 'kinematic_sim'])
def test_a_perturbed_simulator_delays_commands_drops_beams_and_drifts(node, ros_processes,
                                                                      ros_probe):
    proc = ros_processes('rl_nav_sim', node, ros_args=PERTURBED)
    client = SimClient(ros_probe)
    client.wait_ready()
    res = client.reset(use_start=True, start=Pose2D(x=2.0, y=4.0, theta=0.0), use_goal=True)
    assert res.success, res.message
    t0 = stamp_ns(res.stamp)
    steps = 8
    end = t0 + steps * 100_000_000
    client.controller = lambda scan: (0.3, 0.0) if stamp_ns(scan.header.stamp) < end else None
    client.command(0.3)
    x = [client.odom_at(t0 + k * 100_000_000).pose.pose.position.x for k in range(steps + 1)]
    moved = np.diff(x) > 1e-4
    assert moved.tolist()[:3] == [False, False, True], x      # 2 steps late, then moving
    assert x[-1] - 2.0 > 0.05
    scans = np.concatenate([np.array(client.scan_at(t0 + k * 100_000_000).ranges)
                            for k in range(steps)])
    # two thirds of the 30 % read NaN or 0 (the other third +inf, as beams that see nothing)
    lost = np.isnan(scans) | (scans == 0)
    assert 0.15 < lost.mean() < 0.25 and np.isnan(scans).any() and (scans == 0).any()
    # at a steady 0.3 m/s a step moves 3 cm: odometry reports 20 % more
    assert np.diff(x)[-1] == pytest.approx(1.2 * 0.03, abs=0.002), x
    assert 'perturbed:' in wait_for(lambda: 'perturbed:' in proc.output() and proc.output(),
                                    10.0, message='the perturbation logged')
