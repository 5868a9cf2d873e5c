"""docs/DEPLOY.md's commands, as a reader copies them: each `-p` names a parameter of its
node with a valid value, and the commands run against sim_node (the simulator stands in
for the robot's drivers): the agent drives on TwistStamped with the driver-style QoS and
no reset service, the goal command is taken, the contract suite passes, the export
writes an ONNX file."""

import os
import pathlib
import re
import shlex
import signal
import subprocess
import time

import pytest
import yaml
from geometry_msgs.msg import TwistStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosharness import wait_for

import test_planner_node

from rl_nav_agent.nodes.agent_params import PARAMS as AGENT
from rl_nav_agent.nodes.planner_node import PARAMS as PLANNER
from rl_nav_common.param_table import check_values, defaults
from rl_nav_sim.nodes.sim_params import PARAMS as SIM

pytestmark = pytest.mark.ros
ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = ROOT / 'docs' / 'DEPLOY.md'
TABLES = {'agent_node': AGENT, 'sim_node': SIM, 'planner_node': PLANNER}


def commands() -> list[str]:
    """Each command of the page's bash blocks, continuation lines joined."""
    blocks = re.findall(r'```bash\n(.*?)```', PAGE.read_text(), re.S)
    return [c.strip() for b in blocks for c in b.replace('\\\n', ' ').splitlines()
            if c.strip()]


def node_params(command: str) -> dict:
    """{node: {name: value}} of the -p name:=value after each node name in command."""
    out, node, words = {}, None, shlex.split(command)
    for i, word in enumerate(words):
        name = word.split('/')[-1]
        if name in TABLES:
            node = name
            out.setdefault(node, {})
        elif word == '-p' and node is not None:
            key, _, value = words[i + 1].partition(':=')
            out[node][key] = yaml.safe_load(value)
    return out


def test_every_parameter_on_the_page_is_the_nodes_with_a_valid_value():
    seen = 0
    for command in commands():
        for node, values in node_params(command).items():
            table = TABLES[node]
            unknown = set(values) - {p.name for p in table}
            assert not unknown, f'{node} has no parameter {unknown}: {command}'
            check_values({**defaults(table), **values}, table)     # raises with the reason
            seen += len(values)
    assert seen >= 16          # the sim command 1, the agent command 7, the plans' 3 + 5


def test_the_plan_commands_are_the_ones_test_planner_node_runs():
    sim_cmd, planner_cmd, agent_cmd = commands()[3:6]
    assert planner_cmd == 'source env.sh && planner_node'
    for command, node, args in ((sim_cmd, 'sim_node', test_planner_node.SIM_ARGS),
                                (agent_cmd, 'agent_node', test_planner_node.AGENT_ARGS)):
        assert command.startswith(f'source env.sh && {node} --ros-args'), command
        assert node_params(command) == node_params(f'{node} ' + shlex.join(args)), command


def test_the_mapless_plan_commands_are_the_ones_test_planner_node_runs():
    sim_cmd, planner_cmd, agent_cmd = commands()[6:9]
    for command, node, args in ((sim_cmd, 'sim_node', test_planner_node.SCAN_SIM_ARGS),
                                (planner_cmd, 'planner_node',
                                 test_planner_node.SCAN_PLANNER_ARGS),
                                (agent_cmd, 'agent_node', test_planner_node.SCAN_AGENT_ARGS)):
        assert command.startswith(f'source env.sh && {node} --ros-args'), command
        assert node_params(command) == node_params(f'{node} ' + shlex.join(args)), command


def start(command: str) -> subprocess.Popen:
    return subprocess.Popen(['bash', '-c', command], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def stop(proc: subprocess.Popen) -> str:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
    return proc.stdout.read()


def test_the_pages_commands_drive_the_robot_and_check_the_drivers(ros_probe, tmp_path):
    sim_cmd, agent_cmd, goal_cmd, *_, conformance_cmd, export_cmd = commands()
    assert sim_cmd.startswith('source env.sh && sim_node')
    commands_seen = []
    ros_probe.node.create_subscription(
        TwistStamped, 'cmd_vel', commands_seen.append,
        QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT))
    sim, agent = start(sim_cmd), None
    try:
        agent = start(agent_cmd)
        # lockstep can finish the sim's first episode before this probe has matched the
        # agent's publisher: once it has, the page's goal command starts the episode watched
        wait_for(lambda: ros_probe.node.count_publishers('/cmd_vel') > 0, 120.0,
                 message="the agent's cmd_vel publisher")
        goal = subprocess.run(['bash', '-c', goal_cmd], cwd=ROOT, capture_output=True,
                              text=True, timeout=60)
        assert goal.returncode == 0 and 'publishing #1' in goal.stdout, goal.stderr
        try:
            wait_for(lambda: any(abs(c.twist.linear.x) > 0.01 for c in commands_seen), 120.0,
                     message='the agent driving the robot on TwistStamped')
        except AssertionError as e:
            raise AssertionError(f'{e}; {len(commands_seen)} commands seen\nagent:\n'
                                 f'{stop(agent)[-3000:]}\nsim:\n{stop(sim)[-3000:]}') from None
        assert all(c.header.frame_id for c in commands_seen[-5:]), commands_seen[-1]
        time.sleep(2.0)
        assert sim.poll() is None and agent.poll() is None
    finally:
        agent_out = stop(agent) if agent else ''
        sim_out = stop(sim)
    assert 'Traceback' not in agent_out + sim_out, agent_out[-3000:] + sim_out[-3000:]
    assert 'policy from policies/sac_random_obstacles.npz' in agent_out, agent_out[-3000:]
    # the contract suite against the "drivers", as the page runs it, on this test's own
    # domain (its simulator and agent have stopped): left to itself, scripts/run_tests.sh
    # draws a domain from its pid, and the inherited xdist worker name shifts it again, so
    # it could land on the other worker's domain and meet that test's simulators
    env = {**os.environ, 'RL_NAV_TEST_DOMAIN_ID': os.environ['ROS_DOMAIN_ID']}
    env.pop('PYTEST_XDIST_WORKER', None)
    done = subprocess.run(['bash', '-c', conformance_cmd], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert ' passed' in done.stdout
    out = pathlib.Path('/tmp/deploy_policy.onnx')
    out.unlink(missing_ok=True)
    done = subprocess.run(['bash', '-c', export_cmd], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0 and out.stat().st_size > 50_000, done.stderr
    out.unlink()
