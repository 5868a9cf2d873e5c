"""The policy shipped in policies/: as good as its model card says (checked again here, in
the simulator core, on held-out seeds), and agent_node drives with it from the file alone
(no trainer), through a real simulator."""

import json
import pathlib

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_common.episodes import eval_seeds
from rl_nav_msgs.msg import EpisodeResult
from rl_nav_tools.learning.core_training import evaluate

ROOT = pathlib.Path(__file__).resolve().parents[1]
CARD = json.loads((ROOT / 'policies' / 'expected.json').read_text())
POLICY = ROOT / 'policies' / CARD['file']


def test_the_file_is_small_and_says_how_it_was_made():
    assert POLICY.stat().st_size < 200 * 1024
    bundle, provenance = load_policy(POLICY)
    assert provenance['command'] and provenance['seed'] is not None
    assert provenance['eval']['episodes'] == 100
    assert bundle.algorithm == 'sac' and bundle.obs_dim == ObservationConfig().dim == 45


def test_the_shipped_policy_is_as_good_as_its_model_card():
    bundle, _ = load_policy(POLICY)
    policy = Policy(bundle.obs_dim, bundle.act_dim)
    policy.load(bundle)
    result = evaluate(policy, CARD['core_episodes'])
    margin = CARD['margin']
    assert result['success'] >= CARD['core_success'] - margin, result
    assert result['collision'] <= CARD['core_collision'] + margin, result


@pytest.mark.ros
def test_agent_node_drives_with_the_policy_file_alone(ros_processes, ros_probe, tmp_path):
    results = []
    ros_probe.node.create_subscription(
        EpisodeResult, 'episode_results', results.append,
        QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    ros_processes('rl_nav_sim', 'sim_node')
    seeds = eval_seeds(3)
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', f'policy_file:={POLICY}', '-p', 'episodes:=3',    # mode auto: evaluate
        '-p', f"episode_seeds:=[{','.join(map(str, seeds))}]"])
    assert agent.wait(timeout=120) == 0, agent.output()       # finished its episodes
    assert f'policy from {POLICY}' in agent.output()
    assert 'numpy inference' in agent.output() and 'evaluate: 1 robot(s)' in agent.output()
    for k in (1, 2, 3):                                   # an outcome line per episode
        assert f'episode {k}: ' in agent.output(), agent.output()
    assert 'transition' not in agent.output().lower()     # nothing held for a trainer
    wait_for(lambda: len(results) == 3, 10.0, message='three episode results')
    assert sorted(r.world_seed for r in results) == sorted(seeds)
    assert sum(r.outcome == EpisodeResult.OUTCOME_GOAL_REACHED for r in results) >= 2

    broken = tmp_path / 'broken.npz'
    broken.write_bytes(b'no')
    bad = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', f'policy_file:={broken}'])
    assert bad.wait(timeout=60) == 2
    assert 'parameter policy_file' in bad.output() and 'broken.npz' in bad.output()
