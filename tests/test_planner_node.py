"""map -> planner_node -> plan -> agent_node -> cmd_vel over DDS: on held-out seeds of the
large maze where the shipped policy alone times out (tests/test_plan_following.py shows
that in the core), the stack with sim_node's map reaches every goal; the planner's plans
are in the map's frame and end at the goal, and it refuses goals in another frame or inside
an obstacle with the reason. With map_source scans it needs no map: planned on what the
robot's own scans have shown, the stack leaves mazes the policy alone times out in."""

import contextlib

import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rosharness import RosProcess, wait_for

from rl_nav_common.qos import LATCHED, STREAM
from rl_nav_msgs.msg import EpisodeResult

pytestmark = pytest.mark.ros
SEEDS = [1000002, 1000004]        # the policy alone times out on both (1,500 steps)
# the first 20 held-out mazes: the shipped policy alone times out on these four (400 steps)
MAZE_TIMEOUTS = [1000003, 1000004, 1000009, 1000015]
# docs/DEPLOY.md's commands without a map. In lockstep the simulator steps as fast as the
# agent answers, and plans made beside it would arrive many steps late (two of these four
# goals were lost one run in two): plan_wait holds a step whose plan is older than
# plan_timeout (a replan_period and a half) until a fresh one comes, as on a robot in real
# time
SCAN_SIM_ARGS = ['-p', 'world:=maze', '-p', 'publish_map:=false']
SCAN_PLANNER_ARGS = ['-p', 'map_source:=scans']
SCAN_AGENT_ARGS = ['-p', 'policy_file:=policies/sac_random_obstacles.npz',
                   '-p', 'plan_timeout:=1.5', '-p', 'plan_wait:=0.3']
# docs/DEPLOY.md's plan commands (tests/test_deploy_doc.py checks the page against these)
SIM_ARGS = ['-p', 'world:=maze_large']
AGENT_ARGS = ['-p', 'policy_file:=policies/sac_random_obstacles.npz', '-p', 'max_steps:=1500']


@contextlib.contextmanager
def plan_stack(node, sim_args, planner_args, agent_args, seeds, started, timeout,
               agent_first=False):
    """sim_node, planner_node and, once the planner has logged `started` (as docs/DEPLOY.md
    starts the stack: the planner is up before the agent drives), agent_node on `seeds`;
    with agent_first the agent before the planner (its plan_wait waits for a planner
    before its first episode, which the test checks); yields (plans, results, planner,
    agent) once every episode has ended, and stops the three however the checks end."""
    plans, results = [], []
    node.create_subscription(Path, 'plan', plans.append, LATCHED)
    node.create_subscription(EpisodeResult, 'episode_results', results.append, STREAM)
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=sim_args)
    planner = agent = None

    def start_agent():
        return RosProcess('rl_nav_agent', 'agent_node', ros_args=[
            *agent_args, '-p', f'episode_seeds:={seeds}', '-p', f'episodes:={len(seeds)}'])
    try:
        if agent_first:
            agent = start_agent()
            wait_for(lambda: 'waiting for a planner on /plan' in agent.output(), 60.0,
                     message=f'the agent waiting for a planner\n{agent.output()[-2000:]}')
            assert not results
        planner = RosProcess('rl_nav_agent', 'planner_node', ros_args=planner_args)
        wait_for(lambda: started in planner.output(), 60.0,
                 message=f'the planner starting\n{planner.output()[-2000:]}')
        agent = agent or start_agent()
        wait_for(lambda: len(results) >= len(seeds), timeout,
                 message=f'{len(seeds)} episodes\n{agent.output()[-2000:]}\n'
                 f'{planner.output()[-2000:]}')
        assert [r.world_seed for r in results] == seeds
        yield plans, results, planner, agent
    finally:
        for proc in (agent, planner, sim):
            if proc is not None:
                proc.stop()
    assert 'Traceback' not in planner.output() + agent.output(), planner.output()[-3000:]


def test_the_agent_follows_the_planners_plan_to_goals_it_cannot_find_alone(ros_probe):
    node = ros_probe.node
    goals = []
    node.create_subscription(PoseStamped, 'goal_pose', goals.append, LATCHED)
    # a plan made on any episode's map, from its first odometry, on any core
    with plan_stack(node, SIM_ARGS, [], AGENT_ARGS, SEEDS, 'planning on', 600.0) as (
            plans, results, planner, _):
        assert all(r.outcome == EpisodeResult.OUTCOME_GOAL_REACHED for r in results), \
            [(r.world_seed, r.outcome, r.steps) for r in results]
        made = [p for p in plans if p.poses]
        assert len(made) >= 10, len(plans)        # remade every second on the way
        assert {p.header.frame_id for p in made} == {'odom'}
        last = made[-1].poses[-1].pose.position
        wait_for(lambda: goals, 10.0, message='the latched goal_pose')
        goal = goals[-1].pose.position
        assert (last.x, last.y) == pytest.approx((goal.x, goal.y), abs=1e-6)
        # goals it cannot plan for: in another frame, and in the room's outer wall
        pub = node.create_publisher(PoseStamped, 'goal_pose', LATCHED)
        for frame, x, why in (('map', 3.0, "frame 'map' is not the map's 'odom'"),
                              ('odom', -0.05, 'is inside an obstacle: no plan')):
            msg = PoseStamped()
            msg.header.frame_id = frame
            msg.pose.position.x, msg.pose.position.y = x, 1.0
            pub.publish(msg)
            wait_for(lambda: why in planner.output(), 30.0,
                     message=f'{why!r}\n{planner.output()[-2000:]}')
        wait_for(lambda: plans and not plans[-1].poses, 10.0,
                 message='an empty plan: the agent steers for the goal itself')


def test_with_map_source_scans_the_planner_needs_no_map_and_leads_out_of_mazes(ros_probe):
    """sim_node without its map message; planner_node plans on the grid it builds from
    scan and odom: the shipped policy reaches the goals of the four mazes it times out in
    alone (tests/test_plan_following.py's MAZE_TIMEOUTS, in the core). The agent is
    started first: with plan_wait it begins no episode before the planner is there (in
    lockstep a whole episode passed before a planner started beside it was discovered)."""
    with plan_stack(ros_probe.node, SCAN_SIM_ARGS, SCAN_PLANNER_ARGS, SCAN_AGENT_ARGS,
                    MAZE_TIMEOUTS, 'planning on /scan', 300.0, agent_first=True) as (
                        plans, results, planner, agent):
        assert all(r.outcome == EpisodeResult.OUTCOME_GOAL_REACHED for r in results), \
            ([(r.world_seed, r.outcome, r.steps) for r in results], planner.output()[-3000:],
             agent.output())
        assert 'no free path' not in planner.output()
        made = [p for p in plans if p.poses]
        assert len(made) >= 5 and {p.header.frame_id for p in made} == {'odom'}
