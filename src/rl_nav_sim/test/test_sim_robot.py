"""SimRobot's command bookkeeping without DDS: what sim_node does with each cmd_vel."""

import math

from geometry_msgs.msg import Twist, TwistStamped

from rl_nav_sim.nodes.sim_base import GROSS, SimRobot


class Said:
    def __init__(self):
        self.lines = []

    def warn(self, kind, text):
        self.lines.append((kind, text))


def twist(v, w, stamped=False):
    msg = TwistStamped() if stamped else Twist()
    t = msg.twist if stamped else msg
    t.linear.x, t.angular.z = v, w
    return msg


def test_a_valid_command_is_taken_stamped_or_not():
    robot, said = SimRobot(0, 'robot_0/'), Said()
    robot.take_command(twist(0.3, -0.5), 7, said, 0.5, 2.0)
    assert robot.command == (0.3, -0.5) and robot.fresh and robot.last_command_ns == 7
    robot.take_command(twist(0.1, 0.2, stamped=True), 9, said, 0.5, 2.0)
    assert robot.command == (0.1, 0.2) and robot.last_command_ns == 9
    assert not said.lines and robot.rejected == 0


def test_a_non_finite_command_stops_the_robot_and_is_counted():
    robot, said = SimRobot(0, 'robot_0/'), Said()
    robot.take_command(twist(0.3, 0.0), 1, said, 0.5, 2.0)
    robot.take_command(twist(math.nan, 0.0), 2, said, 0.5, 2.0)
    robot.take_command(twist(0.1, math.inf), 3, said, 0.5, 2.0)
    assert robot.command == (0.0, 0.0) and robot.rejected == 2 and robot.fresh
    assert [k for k, _ in said.lines] == [('robot_0/', 'non-finite')] * 2
    assert '2 rejected so far' in said.lines[-1][1] and 'robot stopped' in said.lines[-1][1]


def test_a_gross_command_is_warned_of_and_left_to_the_core_to_clamp():
    robot, said = SimRobot(0, ''), Said()
    robot.take_command(twist(GROSS * 0.5 + 0.1, 0.0), 1, said, 0.5, 2.0)
    assert robot.command == (GROSS * 0.5 + 0.1, 0.0) and robot.rejected == 0
    assert said.lines[0][0] == ('', 'gross') and 'clamped' in said.lines[0][1]
    robot.take_command(twist(GROSS * 0.5, GROSS * 2.0), 2, said, 0.5, 2.0)   # at the bound
    assert len(said.lines) == 1
