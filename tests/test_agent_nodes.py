"""sim_node + agent_node + trainer_node as real processes: the learning loop over topics."""

import pathlib

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_msgs.msg import EpisodeResult, PolicyWeights, Tensor, TransitionBatch

pytestmark = pytest.mark.ros

STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
SMALL_TRAINER = ['-p', 'learning_starts:=150', '-p', 'publish_every:=40',
                 '-p', 'checkpoint_every:=80', '-p', 'hidden:=[32, 32]', '-p', 'batch_size:=32',
                 '-p', 'stats_period:=0.5']


class Listener:
    def __init__(self, probe):
        self.transitions, self.weights, self.results = [], [], []
        node = probe.node
        node.create_subscription(TransitionBatch, 'transition_batches',
                                 lambda m: self.transitions.extend(m.transitions), STREAM)
        node.create_subscription(PolicyWeights, 'policy_weights', self.weights.append, LATCHED)
        node.create_subscription(EpisodeResult, 'episode_results', self.results.append, STREAM)
        self.pub = node.create_publisher(PolicyWeights, 'policy_weights', LATCHED)

    def version_seen(self) -> int:
        return max((t.policy_version for t in list(self.transitions)), default=0)


def trainer(run_dir):
    return RosProcess('rl_nav_agent', 'trainer_node',
                      ros_args=['-p', f'run_dir:={run_dir}', *SMALL_TRAINER])


def test_learning_loop_restarts_and_bad_weights(ros_probe, tmp_path):
    run_dir = tmp_path / 'run'
    listen = Listener(ros_probe)
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room'])
    train = trainer(run_dir)
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=['-p', 'max_steps:=60'])
    procs = [sim, train, agent]
    try:
        # transitions flow, weights come back, the agent acts with newer policies
        wait_for(lambda: listen.version_seen() >= 2, 120.0,
                 message='transitions produced by policy v2 or later')
        t = listen.transitions[-1]
        assert len(t.observation) == ObservationConfig().dim == 45 and len(t.action) == 2
        # results of the first episodes can predate our subscription's discovery
        wait_for(lambda: any(r.steps > 0 for r in listen.results), 30.0,
                 message='an episode result with steps')
        # the weights reach the agent and us by different paths: ours may come later
        wait_for(lambda: listen.weights, 30.0, message='the latched policy weights')
        assert listen.weights[-1].algorithm == 'sac'
        seqs = [m.sequence for m in listen.transitions]
        assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))      # nothing lost here

        # kill the trainer: the agent keeps acting; a new trainer resumes from the checkpoint
        wait_for(lambda: (run_dir / 'checkpoint.pt').exists(), 60.0, message='a checkpoint')
        assert train.stop() == 0
        assert 'updates, policy v' in train.output() and ' 0 lost' in train.output()
        before = listen.version_seen()
        n = len(listen.transitions)
        wait_for(lambda: len(listen.transitions) > n + 50, 30.0,
                 message='transitions while the trainer is down')
        published = max(w.version for w in listen.weights)
        torn = run_dir / 'checkpoint.pt.x1y2.tmp'         # what a write cut short leaves
        torn.write_bytes(b'PK\x03\x04 half a zip')
        n_weights = len(listen.weights)
        train = trainer(run_dir)
        procs[1] = train
        wait_for(lambda: 'resumed at' in train.output(), 30.0, message='trainer resuming')
        assert not torn.exists() and 'unfinished checkpoint write' in train.output()
        # the resumed trainer numbers its versions above all the earlier ones
        wait_for(lambda: len(listen.weights) > n_weights, 30.0, message='resumed weights')
        assert listen.weights[n_weights].version > published
        wait_for(lambda: listen.version_seen() > before, 90.0,
                 message='a policy newer than before the restart')

        # corrupt weights: rejected with a log line, the old policy keeps acting
        bad = PolicyWeights(version=10_000, algorithm='sac', network=listen.weights[-1].network,
                            observation_dim=ObservationConfig().dim, action_dim=2,
                            tensors=[Tensor(name='net.0.weight', shape=[3, 3],
                                            data=np.zeros(9, np.float32).tolist())])
        listen.pub.publish(bad)
        wait_for(lambda: 'rejected policy weights v10000' in agent.output(), 30.0,
                 message='the agent to reject the bad weights')
        n = len(listen.transitions)
        wait_for(lambda: len(listen.transitions) > n + 20, 30.0, message='more transitions')
        assert listen.version_seen() < 10_000
        assert agent.running()

        # restart the simulator: the agent aborts the episode and carries on
        assert sim.stop() == 0
        sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room'])
        procs[0] = sim
        n_results = len(listen.results)
        n = len(listen.transitions)
        wait_for(lambda: len(listen.transitions) > n + 50 and len(listen.results) > n_results,
                 60.0, message='the agent acting in the restarted simulator')
        assert agent.running()
    finally:
        codes = [p.stop() for p in reversed(procs)]
    assert codes == [0, 0, 0], [p.output()[-2000:] for p in procs]
    assert pathlib.Path(run_dir / 'metrics.csv').read_text().count('\n') > 2


def test_trainer_keeps_a_corrupt_checkpoint_and_starts_afresh(tmp_path):
    run_dir = tmp_path / 'run'
    run_dir.mkdir()
    (run_dir / 'checkpoint.pt').write_bytes(b'PK\x03\x04 this is not a checkpoint')
    proc = trainer(run_dir)
    try:
        wait_for(lambda: 'cannot resume' in proc.output(), 30.0, message='the refusal')
    finally:
        assert proc.stop() == 0
    kept = list(run_dir.glob('checkpoint.unreadable-*.pt'))
    assert len(kept) == 1 and kept[0].read_bytes().startswith(b'PK\x03\x04 this is not')


def test_one_agent_serves_two_robots_with_batched_inference(ros_probe):
    listen = Listener(ros_probe)
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room',
                                                         '-p', 'n_robots:=2'])
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'robots:=[robot_0, robot_1]', '-p', 'max_steps:=30'])
    try:
        wait_for(lambda: {t.robot_id for t in list(listen.transitions)} ==
                 {'robot_0', 'robot_1'} and len(listen.results) >= 4, 60.0,
                 message='transitions and episode ends of both robots')
        for robot in ('robot_0', 'robot_1'):
            mine = [t for t in listen.transitions if t.robot_id == robot]
            seqs = [t.sequence for t in mine]
            assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))   # per-robot sequence
    finally:
        codes = [agent.stop(), sim.stop()]
    assert codes == [0, 0]


def test_evaluate_executable_reports_held_out_episodes(tmp_path):
    import json

    from rl_nav_agent.training.checkpoint import save_checkpoint
    from rl_nav_agent.training.learner import LearnerConfig, OffPolicyLearner
    learner = OffPolicyLearner(LearnerConfig(hidden=(16, 16)), ObservationConfig().dim, 2)
    learner.new_policy_version()
    save_checkpoint(tmp_path / 'checkpoint.pt', learner.state())
    # both ends on geometry_msgs/TwistStamped (cmd_vel_type): the robot drives on them
    stamped = ['-p', 'cmd_vel_type:=twist_stamped']
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room', *stamped])
    try:
        ev = RosProcess('rl_nav_tools', 'evaluate', args=[
            '--checkpoint', str(tmp_path / 'checkpoint.pt'), '--episodes', '3',
            '--out', str(tmp_path / 'eval.json'), '--render', str(tmp_path / 'first.png'),
            '--world', 'empty_room', '--timeout', '120'],
            ros_args=['-p', 'max_steps:=40', *stamped])
        assert ev.wait(timeout=150) == 0, ev.output()
    finally:
        sim.stop()
    summary = json.loads((tmp_path / 'eval.json').read_text())
    assert summary['episodes'] == 3
    assert summary['seeds'] == [1_000_000, 1_000_001, 1_000_002]        # held-out seeds
    assert summary['mean_path_length_m'] > 0.2, summary      # the commands moved it
    assert abs(summary['success_rate'] + summary['collision_rate'] + summary['timeout_rate']
               - 1.0) < 1e-9
    assert (tmp_path / 'first.png').read_bytes()[:4] == b'\x89PNG'
    assert 'SPL' in ev.output()
    missing = str(tmp_path / 'missing.pt')
    bad = RosProcess('rl_nav_tools', 'evaluate', args=['--checkpoint', missing])
    assert bad.wait(timeout=60) == 2 and 'missing.pt' in bad.output()


def test_evaluate_without_resets_runs_more_than_the_held_out_seeds_and_sigint_summarises(
        tmp_path):
    """Two defects found on a simulator without a reset service: --episodes above 100 was
    refused even with use_reset:=false (no seeds used), and SIGINT ended evaluate with a
    traceback instead of the summary of the episodes so far."""
    import json
    import signal

    from rl_nav_agent.training.checkpoint import save_checkpoint
    from rl_nav_agent.training.learner import LearnerConfig, OffPolicyLearner
    learner = OffPolicyLearner(LearnerConfig(hidden=(16, 16)), ObservationConfig().dim, 2)
    learner.new_policy_version()
    save_checkpoint(tmp_path / 'checkpoint.pt', learner.state())
    args = ['--checkpoint', str(tmp_path / 'checkpoint.pt'), '--episodes', '150',
            '--out', str(tmp_path / 'eval.json'), '--timeout', '300']
    # with resets: refused before anything runs, saying why and what to do
    refused = RosProcess('rl_nav_tools', 'evaluate', args=args)
    assert refused.wait(timeout=60) == 2, refused.output()
    assert 'there are 100 held-out seeds' in refused.output()
    assert 'use_reset:=false' in refused.output()
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room'])
    try:
        ev = RosProcess('rl_nav_tools', 'evaluate', args=args, ros_args=[
            '-p', 'use_reset:=false', '-p', 'max_steps:=20', '-p', 'goal_source:=parameter',
            '-p', 'fixed_goal:=[30.0, 30.0]'])     # unreachable: every episode times out
        wait_for(lambda: ev.output().count('episode ') >= 2 or not ev.running(), 120.0,
                 message='two episodes evaluated without resets')
        assert ev.running(), ev.output()
        ev.proc.send_signal(signal.SIGINT)
        code = ev.wait(timeout=30)
    finally:
        sim.stop()
    out = ev.output()
    assert code == 130, out
    assert 'Traceback' not in out and 'interrupted after' in out and 'SPL' in out, out
    summary = json.loads((tmp_path / 'eval.json').read_text())
    assert summary['interrupted'] and 2 <= summary['episodes'] < 150
    assert summary['timeout_rate'] == 1.0


def test_progress_along_the_simulators_map_reaches_the_rewards_over_topics(ros_probe):
    """agent_node with progress 'path' subscribes to the simulator's map (latched) and pays
    progress along its shortest path: in mazes the transitions' rewards are no longer the
    straight progress their own poses give, the reward layout says so, and the trail's
    inputs (trail_radius) travel in the observations."""
    import math
    from rl_nav_agent.core.task import TaskConfig
    listen = Listener(ros_probe)
    sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=maze'])
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'progress:=path', '-p', 'trail_radius:=2.0', '-p', 'max_steps:=80'])
    task = TaskConfig(progress='path')
    try:
        wait_for(lambda: len(listen.transitions) >= 300, 60.0, message='300 transitions')
    finally:
        codes = [agent.stop(), sim.stop()]
    assert codes == [0, 0], agent.output()[-2000:]
    assert "progress 'path': rewards from a map of" in agent.output()
    moved = []
    for t in listen.transitions:
        assert t.reward_layout == task.reward_layout and math.isfinite(t.reward)
        assert len(t.observation) == ObservationConfig(trail_radius=2.0).dim
        if t.terminated:
            continue
        straight = (math.hypot(t.goal[0] - t.pose[0], t.goal[1] - t.pose[1])
                    - math.hypot(t.goal[0] - t.next_pose[0], t.goal[1] - t.next_pose[1]))
        moved.append(abs(t.reward + task.step_cost - straight))
    # a step's path progress differs from its straight progress wherever the path bends
    # away from the goal's line: a good share of the steps in mazes, mostly by up to a
    # step's travel (more now and then where the robot rounds a wall's end: the path
    # length's smoothing window, core/plan.py, loses the cells beyond it; a potential's
    # differences add up to its change all the same)
    assert sum(d > 0.005 for d in moved) > len(moved) // 10, sorted(moved)[-20:]
    assert sum(d > 0.1 for d in moved) <= len(moved) // 20 and max(moved) < 1.0, \
        sorted(moved)[-20:]
