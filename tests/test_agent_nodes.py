"""sim_node + agent_node + trainer_node as real processes: the learning loop over topics."""

import pathlib

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosharness import RosProcess, wait_for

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
        assert len(t.observation) == 25 and len(t.action) == 2
        assert any(r.steps > 0 for r in listen.results)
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
        train = trainer(run_dir)
        procs[1] = train
        wait_for(lambda: 'resumed at' in train.output(), 30.0, message='trainer resuming')
        wait_for(lambda: listen.version_seen() > before, 90.0,
                 message='a policy newer than before the restart')

        # corrupt weights: rejected with a log line, the old policy keeps acting
        bad = PolicyWeights(version=10_000, algorithm='sac', network=listen.weights[-1].network,
                            observation_dim=25, action_dim=2,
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
