"""rl_nav_msgs: the interfaces build, import, and cross two real processes intact."""

import importlib
import math

import pytest
from rosharness import RosProcess, wait_for

MESSAGES = ['Contact', 'EpisodeResult', 'PolicyWeights', 'Tensor', 'TrainingStats',
            'Transition', 'TransitionBatch']


def _value(type_str: str, depth: int, salt: int):
    """A non-default value of a ROS IDL type string (as in get_fields_and_field_types)."""
    if type_str.startswith('sequence<'):
        inner = type_str[len('sequence<'):-1]
        return [_value(inner, depth + 1, salt + i) for i in range(3)]
    if type_str.endswith(']'):                 # a fixed-size array, e.g. float[3]
        inner, size = type_str[:-1].split('[')
        return [_value(inner, depth + 1, salt + i) for i in range(int(size))]
    if type_str == 'boolean':
        return salt % 2 == 0
    if type_str in ('uint8', 'octet', 'byte'):
        return 200 - salt
    if type_str in ('uint32', 'int32'):
        return 70000 + salt
    if type_str in ('uint64', 'int64'):
        return 2 ** 40 + salt          # does not fit 32 bits
    if type_str == 'float':
        return 1.5 + 0.25 * salt       # exact in float32
    if type_str == 'double':
        return 0.1 + salt
    if type_str == 'string':
        return f'robot_{salt}'
    if '/' in type_str:
        package, name = type_str.split('/')
        cls = getattr(importlib.import_module(f'{package}.msg'), name)
        return filled(cls, depth + 1, salt)
    raise NotImplementedError(type_str)


def filled(cls, depth: int = 0, salt: int = 1):
    """An instance of message class cls with every field set to a non-default value."""
    msg = cls()
    for i, (field, type_str) in enumerate(cls.get_fields_and_field_types().items()):
        if depth > 1 and type_str.startswith('sequence<') and '/' in type_str:
            continue  # keep nested batches small
        setattr(msg, field, _value(type_str, depth, salt + i))
    return msg


def message_class(name):
    return getattr(importlib.import_module('rl_nav_msgs.msg'), name)


@pytest.mark.parametrize('name', MESSAGES)
def test_message_imports_and_roundtrips_through_serialization(name):
    from rclpy.serialization import deserialize_message, serialize_message
    cls = message_class(name)
    msg = filled(cls)
    assert msg != cls(), 'the filler must change every field'
    assert deserialize_message(serialize_message(msg), cls) == msg


def test_transition_keeps_terminated_and_truncated_apart():
    cls = message_class('Transition')
    fields = cls.get_fields_and_field_types()
    assert fields['terminated'] == 'boolean' and fields['truncated'] == 'boolean'
    assert fields['sequence'] == 'uint64'
    assert fields['observation'] == 'sequence<float>'
    t = cls(terminated=True, truncated=False, log_prob=math.nan)
    assert t.terminated and not t.truncated and math.isnan(t.log_prob)


def test_episode_outcomes_are_distinct_constants():
    cls = message_class('EpisodeResult')
    outcomes = [cls.OUTCOME_GOAL_REACHED, cls.OUTCOME_COLLISION, cls.OUTCOME_TIMEOUT,
                cls.OUTCOME_ABORTED]
    assert len(set(outcomes)) == 4


def test_reset_service_request_and_response():
    from rl_nav_msgs.srv import ResetEpisode
    req = ResetEpisode.Request(use_seed=True, seed=2 ** 33, world='maze')
    req.start.theta = 1.25
    assert (req.seed, req.world, req.start.theta) == (2 ** 33, 'maze', 1.25)
    res = ResetEpisode.Response(success=True, episode_id=7)
    res.goal_pose.header.frame_id = 'odom'
    assert res.goal_pose.header.frame_id == 'odom' and res.episode_id == 7


def test_policy_weights_carry_raw_float_tensors():
    tensor_cls = message_class('Tensor')
    fields = tensor_cls.get_fields_and_field_types()
    assert fields == {'name': 'string', 'shape': 'sequence<uint32>', 'data': 'sequence<float>'}


@pytest.mark.ros
def test_every_message_type_crosses_two_real_processes(ros_probe):
    """test -> relay A (process) -> relay B (process) -> test, for every rl_nav_msgs type."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    relays, received, publishers, samples = [], {}, {}, {}
    try:
        for name in MESSAGES:
            msg_type = f'rl_nav_msgs/msg/{name}'
            base = f'/interfaces_test/{name.lower()}'
            for hop_in, hop_out in (('in', 'mid'), ('mid', 'out')):
                relays.append(RosProcess('rl_nav_tools', 'relay_node', ros_args=[
                    '-p', f'message_type:={msg_type}', '-p', 'depth:=10',
                    '-r', f'__node:=relay_{name.lower()}_{hop_in}',
                    '-r', f'input:={base}/{hop_in}', '-r', f'output:={base}/{hop_out}']))
            cls = message_class(name)
            samples[name] = filled(cls)
            received[name] = []
            ros_probe.node.create_subscription(
                cls, f'{base}/out', lambda m, n=name: received[n].append(m), qos)
            publishers[name] = ros_probe.node.create_publisher(cls, f'{base}/in', qos)

        def all_arrived():
            for name, pub in publishers.items():
                if not received[name]:
                    pub.publish(samples[name])  # until the relay chain is discovered
            return all(received.values())

        wait_for(all_arrived, timeout=60.0, interval=0.2,
                 message='every message type to come back through both relays')
        for name in MESSAGES:
            assert received[name][0] == samples[name], f'{name} changed in transit'
    finally:
        codes = {r.cmd[-1]: r.stop() for r in relays}
    assert all(code == 0 for code in codes.values()), codes
    assert all('relayed' in r.output() for r in relays)


@pytest.mark.ros
def test_relay_rejects_unknown_message_type_with_clear_error():
    proc = RosProcess('rl_nav_tools', 'relay_node',
                      ros_args=['-p', 'message_type:=rl_nav_msgs/msg/NoSuchThing'])
    code = proc.wait(timeout=30)
    assert code == 2
    assert "has no message 'NoSuchThing'" in proc.output()
