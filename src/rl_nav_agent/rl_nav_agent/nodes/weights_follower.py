"""The agent's policy source: a policy file given at start, or the policy_weights of one
trainer. The first trainer heard is followed; weights of another are refused while the
followed one still publishes (two trainers on one domain would interleave two learners'
policies), and followed once it is gone. Weights that do not build are refused with the
reason, and the agent keeps acting with what it has."""

from __future__ import annotations

from rl_nav_common.complaints import kind_of
from rl_nav_common.node_main import ConfigError
from rl_nav_common.qos import LATCHED
from rl_nav_msgs.msg import PolicyWeights
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_agent.core.weights import WeightsError
from rl_nav_agent.nodes.messages import msg_to_bundle


class WeightsFollower:
    def __init__(self, node, policy: Policy, complaints, policy_file: str = ''):
        """policy_file: act with it from the start and subscribe no policy_weights (a
        ConfigError says why a file cannot be loaded)."""
        self.node, self.policy, self.complaints = node, policy, complaints
        self.log = node.get_logger()
        self.rejected = 0               # weights that did not build
        self.trainer_id = ''            # the trainer whose weights are taken
        self.refused_trainer = 0        # weights of a second trainer refused
        self.sub = None
        if policy_file:
            self._load_file(policy_file)
        else:
            self.sub = node.create_subscription(PolicyWeights, 'policy_weights',
                                                self._on_weights, LATCHED)

    def _load_file(self, path: str):
        try:
            bundle, provenance = load_policy(path)
            self.policy.load(bundle)
        except WeightsError as exc:
            raise ConfigError(f'parameter policy_file: {exc}') from None
        self.log.info(
            f'policy from {path}: {bundle.algorithm}, {bundle.gradient_steps} updates, '
            f'{self.policy.backend} inference'
            + (f", trained by: {provenance['command']}" if 'command' in provenance else ''))

    def _from_followed_trainer(self, msg: PolicyWeights) -> bool:
        if not msg.trainer_id or msg.trainer_id == self.trainer_id:
            return True
        if self.trainer_id and self.node.count_publishers(self.sub.topic_name) > 1:
            self.refused_trainer += 1
            self.complaints.warn('second trainer', (
                f'refused policy weights v{msg.version} from trainer {msg.trainer_id!r}: this '
                f'agent follows {self.trainer_id!r}, which still publishes; two trainers on '
                f'one ROS domain ({self.refused_trainer} refused so far)'))
            return False
        if self.trainer_id:
            self.log.warning(f'trainer {self.trainer_id!r} is gone: following '
                             f'{msg.trainer_id!r}')
        self.trainer_id = msg.trainer_id
        return True

    def _on_weights(self, msg: PolicyWeights):
        if not self._from_followed_trainer(msg):
            return
        if msg.version == self.policy.version:      # the latched copy of what we have
            return
        if msg.version < self.policy.version:       # a trainer restarted from an older
            self.log.warning(                       # checkpoint, or a bogus version before
                f'policy weights went back from v{self.policy.version} to v{msg.version}: '
                'taking them (trainer restarted?)', throttle_duration_sec=10.0)
        try:
            self.policy.load(msg_to_bundle(msg))
        except WeightsError as exc:
            self.rejected += 1
            self.complaints.warn(kind_of('weights', exc),
                                 f'rejected policy weights v{msg.version} ({msg.algorithm}): '
                                 f'{exc}; keeping v{self.policy.version}')
            return
        self.log.info(f'policy v{msg.version} ({msg.algorithm}, '
                      f'{msg.gradient_steps} updates)', throttle_duration_sec=10.0)
