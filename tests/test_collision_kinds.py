"""learning/collisions.py: each evaluation collision gets its kind (issue #30's point 6),
from the geometry alone and through evaluate() in both simulator cores: a robot that
stands in a crowd is struck while stopped, one that drives blindly ahead hits still walls
and obstacles."""

import math

import numpy as np
import pytest

from rl_nav_agent.core.task import TaskConfig
from rl_nav_tools.learning.collisions import KINDS, collision_kind
from rl_nav_tools.learning.core_training import evaluate


def test_the_kind_comes_from_what_touched_the_robot_its_bearing_and_speed():
    pose, r = (0.0, 0.0, 0.0), 0.18
    assert collision_kind(pose, 0.3, np.zeros((0, 3)), r) == 'still obstacle'
    far = [[2.0, 0.0, 0.2]]
    assert collision_kind(pose, 0.3, far, r) == 'still obstacle'       # a wall, then
    ahead = [[0.40, 0.05, 0.2]]                                         # 2 cm off the footprint
    assert collision_kind(pose, 0.3, ahead, r) == 'moving obstacle'
    behind = [[-0.40, 0.0, 0.2]]
    assert collision_kind(pose, 0.3, behind, r) == 'struck from behind'
    assert collision_kind((0.0, 0.0, math.pi), 0.3, behind, r) == 'moving obstacle'  # ahead now
    assert collision_kind(pose, 0.01, ahead, r) == 'struck while stopped'
    assert collision_kind(pose, 0.01, behind, r) == 'struck while stopped'
    assert set(KINDS) == {'still obstacle', 'moving obstacle', 'struck from behind',
                          'struck while stopped'}


class Constant:
    """A policy that always gives one action: [-1, 0] stands, [1, 0] drives straight."""

    def __init__(self, action):
        self.action = np.asarray(action, np.float32)

    def act(self, obs, deterministic=True):
        return self.action, 0.0, self.action


@pytest.mark.parametrize('core', ['sim_node', 'kinematic_sim'])
def test_evaluate_counts_each_collision_by_its_kind_in_both_cores(core):
    standing = evaluate(Constant([-1.0, 0.0]), 10, world='crowd', core=core)
    kinds = standing['collision_kinds']
    assert standing['collision'] > 0 and sum(kinds.values()) == round(standing['collision'] * 10)
    assert kinds['struck while stopped'] == sum(kinds.values()), kinds
    blind = evaluate(Constant([1.0, 0.0]), 10, task_cfg=TaskConfig(shield_radius=0.0),
                     core=core)
    kinds = blind['collision_kinds']
    assert blind['collision'] >= 0.5 and kinds['still obstacle'] == sum(kinds.values()) \
        == round(blind['collision'] * 10), blind
