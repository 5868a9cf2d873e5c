"""agent_node's navigate_to_goal action (goal_source:=action, rl_nav_msgs/action/
NavigateToGoal) through a real rclpy ActionClient against sim_node, with the shipped
policy and the safety shield: a goal in another frame is refused with the reason, a goal
is reached with feedback on the way, a new goal pre-empts the old, cancel stops the robot
at once, a goal behind a wall ends without a collision and says why, and a simulator that
stops publishing ends the goal."""

import math
import time

import pytest
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.action import ActionClient
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_msgs.action import NavigateToGoal

pytestmark = pytest.mark.ros
R = NavigateToGoal.Result
STREAM = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
FEEDBACK = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
STAMPED = ['-p', 'cmd_vel_type:=twist_stamped']


class Navigator:
    def __init__(self, probe):
        self.client = ActionClient(probe.node, NavigateToGoal, 'navigate_to_goal')
        self.feedback, self.odom, self.cmds = [], [], []
        # feedback read from the action's own topic: rclpy's ActionClient drops feedback it
        # takes after the goal's result (it forgets the goal's feedback callback then), and
        # on loaded cores the result was taken before the last 5 feedback messages were
        probe.node.create_subscription(NavigateToGoal.Impl.FeedbackMessage,
                                       'navigate_to_goal/_action/feedback',
                                       lambda m: self.feedback.append(m.feedback), FEEDBACK)
        probe.node.create_subscription(Odometry, 'odom', self.odom.append, STREAM)
        probe.node.create_subscription(TwistStamped, 'cmd_vel', self.cmds.append, STREAM)

    def pose(self):
        o = self.odom[-1].pose.pose
        return o.position.x, o.position.y

    def send(self, x, y, frame='odom', allowance=0.0):
        goal = NavigateToGoal.Goal(pose=PoseStamped())
        goal.pose.header.frame_id = frame
        goal.pose.pose.position.x, goal.pose.pose.position.y = float(x), float(y)
        goal.time_allowance.sec = int(allowance)
        # wait_for_server sees the server's side matched, not whether the server has yet
        # discovered this client's response reader: an answer sent before it has is lost
        # (once in a fresh-clone CI run, the first goal after start-up). Asked again then,
        # the server takes the new goal (pre-empting the old if it ran): 3 tries of 8 s
        for attempt in range(3):
            future = self.client.send_goal_async(goal)
            try:
                handle = wait_for(lambda: future.done() and future.result(), 8.0,
                                  message='the goal accepted')
                break
            except AssertionError:
                if attempt == 2:
                    raise
        assert handle.accepted
        return handle

    def feedback_covers(self, metres: float) -> bool:
        """At least 3 feedback messages, whose remaining distance fell by over metres."""
        seen = [f.distance_remaining for f in self.feedback]
        return len(seen) >= 3 and seen[0] > seen[-1] + metres

    @staticmethod
    def result(handle, timeout=120.0):
        future = handle.get_result_async()
        wait_for(future.done, timeout, message='the result')
        return future.result().result


def far_point(x, y):
    """A point 2.5 m away inside the 8 x 8 m empty room, toward its centre."""
    a = math.atan2(4.0 - y, 4.0 - x)
    return x + 2.5 * math.cos(a), y + 2.5 * math.sin(a)


def test_navigate_to_goal_through_an_action_client(ros_probe):
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room',
                                                         '-p', 'seed:=3', *STAMPED])
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'policy_file:=policies/sac_random_obstacles.npz', '-p', 'use_reset:=false',
        '-p', 'goal_source:=action', '-p', 'shield_radius:=0.25', *STAMPED])
    nav = Navigator(ros_probe)
    try:
        assert nav.client.wait_for_server(timeout_sec=30.0), agent.output()[-2000:]
        wait_for(lambda: nav.odom, 30.0, message='odometry')
        # 1. another frame than odometry: refused, with the reason
        refused = nav.result(nav.send(1.0, 1.0, frame='map'))
        assert refused.outcome == R.OUTCOME_ABORTED and 'tf2' in refused.message, refused
        # 2. reached, with feedback on the way
        x, y = nav.pose()
        gx, gy = far_point(x, y)
        done = nav.result(nav.send(gx, gy))
        assert done.outcome == R.OUTCOME_GOAL_REACHED, (done, agent.output()[-2000:])
        assert done.distance_remaining <= 0.35 and done.navigation_time.sec >= 1
        # feedback every 0.5 s of sim time; the result travels on another channel and
        # can come before the last feedback messages do
        wait_for(lambda: nav.feedback_covers(1.0), 10.0, message=lambda: (
            f'feedback covering 1 m: {[f.distance_remaining for f in nav.feedback]}'))
        # 3. a new goal pre-empts the old one; the robot drives on to the new one
        x, y = nav.pose()
        seen = len(nav.feedback)
        first = nav.send(*far_point(x, y))
        # as soon as it drives (its first feedback): lockstep covers 2.5 m in under a
        # wall second on a quiet machine
        wait_for(lambda: len(nav.feedback) > seen, 20.0, message="the first goal's feedback")
        second = nav.send(x, y)                  # back where it started
        old = nav.result(first)
        assert old.outcome == R.OUTCOME_ABORTED and 'pre-empted' in old.message, old
        assert nav.result(second).outcome == R.OUTCOME_GOAL_REACHED
        # 4. cancel: the robot is told to stop at once, and stays stopped
        x, y = nav.pose()
        handle = nav.send(*far_point(x, y))
        wait_for(lambda: nav.cmds and abs(nav.cmds[-1].twist.linear.x) > 0.05, 30.0,
                 message='driving')
        cancel = handle.cancel_goal_async()
        wait_for(cancel.done, 10.0, message='the cancel answered')
        result = nav.result(handle)
        assert result.outcome == R.OUTCOME_CANCELED, result
        stop_at = len(nav.cmds)
        time.sleep(1.5)
        after = nav.cmds[stop_at - 1:]
        assert after and all(c.twist.linear.x == 0.0 and c.twist.angular.z == 0.0
                             for c in after), after[-3:]
        # 5. a goal behind the wall: no collision (the shield), and the result says why
        x, y = nav.pose()
        behind = nav.result(nav.send(-1.0, y, allowance=20), timeout=180.0)
        assert behind.outcome == R.OUTCOME_TIMEOUT, behind
        assert 'inside or behind an obstacle' in behind.message, behind
        # 6. the simulator stops publishing: the goal ends, saying so
        x, y = nav.pose()
        handle = nav.send(*far_point(x, y))
        time.sleep(0.5)
        sim.stop()
        gone = nav.result(handle, timeout=30.0)
        assert gone.outcome == R.OUTCOME_ABORTED and 'stopped publishing' in gone.message
    finally:
        codes = [agent.stop(), sim.stop()]
    assert codes == [0, 0], agent.output()[-3000:]
    assert 'Traceback' not in agent.output()
