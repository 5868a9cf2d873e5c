"""The shared node plumbing (rl_nav_common.node_main) and the defects of issue #10, each at
the level of real processes: exit codes, wall-clock housekeeping timers, a checkpoint of
another configuration, best-effort recording, unacknowledged results."""

import hashlib
import signal
import sys
import textwrap

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosharness import RosProcess, wait_for
from sensor_msgs.msg import LaserScan

from rl_nav_msgs.msg import EpisodeResult, TrainingStats, Transition, TransitionBatch
from rl_nav_msgs.srv import ResetEpisode

pytestmark = pytest.mark.ros

STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def program(body: str):
    """argv running a small node through node_main.run."""
    return [sys.executable, '-c', textwrap.dedent('''
        import sys
        from rclpy.node import Node
        from rl_nav_common.node_main import ConfigError, run
        ''') + textwrap.dedent(body)]


def test_exit_codes_configuration_bug_and_signal():
    config = RosProcess('t', 'config', program=program('''
        class N(Node):
            def __init__(self):
                super().__init__('n')
                raise ConfigError('parameter speed: 7 > maximum 5')
        run(N, 'n', sys.argv)
        '''))
    assert config.wait(timeout=30) == 2
    assert 'parameter speed: 7 > maximum 5' in config.output()
    assert 'Traceback' not in config.output()
    bug = RosProcess('t', 'bug', program=program('''
        class N(Node):
            def __init__(self):
                super().__init__('n')
                self.create_timer(0.05, self.tick)
            def tick(self):
                raise ValueError('a bug in a callback, not a configuration')
        run(N, 'n', sys.argv)
        '''))
    assert bug.wait(timeout=30) == 1                  # was 2 ("configuration") before
    assert 'Traceback' in bug.output() and 'a bug in a callback' in bug.output()
    calm = RosProcess('t', 'calm', program=program('''
        class N(Node):
            def __init__(self):
                super().__init__('n')
                print('ready', flush=True)
            def close(self):
                return 'closed cleanly'
        run(N, 'n', sys.argv)
        '''))
    wait_for(lambda: 'ready' in calm.output(), 30.0, message='the node')
    calm.proc.send_signal(signal.SIGTERM)
    assert calm.wait(timeout=30) == 0 and 'closed cleanly' in calm.output()


def batch_of(n, obs_dim=25, start=0):
    msg = TransitionBatch()
    for i in range(start, start + n):
        t = Transition(robot_id='r', sequence=i, observation=[0.1] * obs_dim,
                       action=[0.0, 0.0], reward=0.5, next_observation=[0.1] * obs_dim,
                       policy_version=0, log_prob=-1.0)
        msg.transitions.append(t)
    return msg


def test_trainer_housekeeping_runs_on_wall_time_without_clock(ros_probe, tmp_path):
    """use_sim_time with no /clock: statistics still come (they stalled on ROS time)."""
    stats = []
    node = ros_probe.node
    node.create_subscription(TrainingStats, 'training_stats', stats.append, STREAM)
    pub = node.create_publisher(TransitionBatch, 'transition_batches', STREAM)
    trainer = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-p', f'run_dir:={tmp_path}', '-p', 'use_sim_time:=true', '-p', 'hidden:=[8]',
        '-p', 'learning_starts:=10', '-p', 'batch_size:=8', '-p', 'stats_period:=0.3'])
    try:
        wait_for(lambda: node.count_subscribers('transition_batches') >= 1, 30.0,
                 message='the trainer')
        pub.publish(batch_of(40))
        got = wait_for(lambda: [s for s in list(stats) if s.env_steps == 40], 30.0,
                       message='training statistics without /clock')
        assert got[-1].gradient_steps > 0              # the update timer ran too
    finally:
        assert trainer.stop() == 0


def test_agent_asks_for_resets_on_wall_time_without_clock(ros_probe):
    calls = []

    def reset(request, response):
        calls.append(request.seed)
        response.success = False
        response.message = 'a test service that refuses'
        return response

    ros_probe.node.create_service(ResetEpisode, 'reset', reset)
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=['-p', 'use_sim_time:=true'])
    try:
        wait_for(lambda: len(calls) >= 2, 30.0, message='reset requests without /clock')
    finally:
        assert agent.stop() == 0


def test_trainer_refuses_a_checkpoint_of_another_configuration(tmp_path):
    from rl_nav_agent.training.checkpoint import save_checkpoint
    from rl_nav_agent.training.learner import LearnerConfig, make_learner
    learner = make_learner(LearnerConfig(algorithm='sac', hidden=(16, 16)), 25, 2)
    path = save_checkpoint(tmp_path / 'checkpoint.pt', learner.state())
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    proc = RosProcess('rl_nav_agent', 'trainer_node', ros_args=[
        '-p', f'run_dir:={tmp_path}', '-p', 'algorithm:=td3', '-p', 'hidden:=[16, 16]'])
    assert proc.wait(timeout=60) == 2, proc.output()
    out = proc.output()
    assert "'sac'" in out and "'td3'" in out and 'Traceback' not in out
    assert hashlib.sha256(path.read_bytes()).hexdigest() == digest
    assert sorted(p.name for p in tmp_path.iterdir()) == ['checkpoint.pt'], \
        'the valid checkpoint was moved or something was written beside it'


def test_recorder_records_best_effort_publishers(ros_probe, tmp_path):
    from rl_nav_agent.bags.replay import iter_messages
    pub = ros_probe.node.create_publisher(LaserScan, 'scan', qos_profile_sensor_data)
    rec = RosProcess('rl_nav_tools', 'recorder_node', ros_args=[
        '-p', f'output:={tmp_path / "bag"}', '-p', 'topics:=[scan]',
        '-p', 'use_sim_time:=false', '-p', 'discovery_period:=0.1'])
    sent = 0
    try:
        wait_for(lambda: ros_probe.node.count_subscribers('scan') >= 1, 30.0,
                 message='the recorder subscribing to a best-effort scan')

        def publish_and_count():
            nonlocal sent
            msg = LaserScan(ranges=[float(sent)] * 4, range_max=3.5)
            pub.publish(msg)
            sent += 1
            return sent >= 30
        wait_for(publish_and_count, 30.0, interval=0.05)
    finally:
        assert rec.stop() == 0
    got = [m for _, _, _, m in iter_messages([tmp_path / 'bag'])]
    assert len(got) >= 20, (len(got), rec.output()[-2000:])
    assert all(len(m.ranges) == 4 for m in got)


def test_agent_warns_when_results_are_not_acknowledged(ros_probe):
    """A subscriber that stopped answering (SIGSTOP) cannot acknowledge the last results:
    the agent says so as it exits instead of ignoring it."""
    relayed = []
    ros_probe.node.create_subscription(EpisodeResult, 'relayed_results', relayed.append,
                                       STREAM)
    listener = RosProcess('rl_nav_tools', 'relay_node', ros_args=[
        '-p', 'message_type:=rl_nav_msgs/msg/EpisodeResult', '-r', 'input:=episode_results',
        '-r', 'output:=relayed_results'])
    agent = RosProcess('rl_nav_agent', 'agent_node', ros_args=[
        '-p', 'mode:=evaluate', '-p', 'episodes:=6', '-p', 'max_steps:=100'])
    node, sim = ros_probe.node, None
    try:
        # no simulator yet, so no result: first the agent, the relay and us find each other
        wait_for(lambda: node.count_publishers('episode_results') >= 1
                 and node.count_subscribers('episode_results') >= 1
                 and node.count_publishers('relayed_results') >= 1, 60.0,
                 message='the agent and the relay')
        sim = RosProcess('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room'])
        # a result that went through the relay: its reader is matched with the agent
        wait_for(lambda: relayed, 60.0, message='a result relayed')
        listener.proc.send_signal(signal.SIGSTOP)
        assert agent.wait(timeout=90) == 0, agent.output()
        assert 'not acknowledged' in agent.output() and 'episode_results' in agent.output()
    finally:
        listener.proc.send_signal(signal.SIGCONT)
        codes = [agent.stop(), listener.stop()] + ([sim.stop()] if sim else [])
    assert codes == [0] * len(codes)


def test_an_agent_started_before_its_trainer_holds_what_it_publishes(ros_probe,
                                                                     ros_processes):
    """The learning topics are volatile: an agent whose transitions and results find no
    reader yet holds them and sends them, in order, once one matches. A subscriber that
    appears seconds after the agent started still gets the first episode's transitions
    (sequence 0 on) and its result."""
    ros_processes('rl_nav_sim', 'sim_node', ros_args=['-p', 'world:=empty_room'])
    agent = ros_processes('rl_nav_agent', 'agent_node', ros_args=['-p', 'max_steps:=20'])
    node = ros_probe.node
    wait_for(lambda: 'no subscriber on /transition_batches yet' in agent.output()
             and 'no subscriber on /episode_results yet' in agent.output(), 60.0,
             message='the agent holding its first messages')
    batches, results = [], []
    node.create_subscription(TransitionBatch, 'transition_batches', batches.append, STREAM)
    node.create_subscription(EpisodeResult, 'episode_results', results.append, STREAM)
    wait_for(lambda: batches and results, 60.0, message='the held messages')
    first = batches[0].transitions
    assert first[0].sequence == 0, [t.sequence for t in first]
    assert [t.sequence for t in first] == list(range(len(first)))
    assert results[0].episode_id == first[0].episode_id
    assert 'a subscriber matched, sending the' in agent.output()
