"""The demo's validation gate (rl_nav_tools.run.stop_validation): the latest weights checked
with their mean action on validation seeds before an early stop, in the simulator core."""

import dataclasses
import pathlib

import pytest

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_agent.core.task import TaskConfig
from rl_nav_agent.core.weights import WeightsError
from rl_nav_common.episodes import (EVAL_SEEDS, EVAL_SEED_BASE, VALIDATION_EPISODES,
                                    validation_seeds)
from rl_nav_tools.run.stop_validation import ValidationGate

SHIPPED = pathlib.Path(__file__).resolve().parents[1] / 'policies' / 'sac_random_obstacles.npz'


def gate(success, collision, episodes=20, wait=100):
    return ValidationGate(success, collision, episodes, wait, ObservationConfig(),
                          TaskConfig())


def test_validation_seeds_are_neither_trained_on_nor_graded():
    seeds = validation_seeds(VALIDATION_EPISODES)
    assert len(set(seeds)) == VALIDATION_EPISODES
    assert min(seeds) >= EVAL_SEED_BASE                 # training draws below this
    assert not set(seeds) & set(EVAL_SEEDS)
    with pytest.raises(ValueError, match='validation seeds'):
        validation_seeds(VALIDATION_EPISODES + 1)


def test_a_policy_passes_a_target_it_meets_and_fails_one_it_does_not():
    """The shipped policy (94 % / 2 % on 50 held-out seeds in the core, its model card) on
    20 validation seeds: it meets 75 % / 15 %, and not 100 % success."""
    bundle = load_policy(SHIPPED)[0]
    easy = gate(0.75, 0.15)
    assert easy.check(bundle, episodes=300)
    [c] = easy.checks
    assert c['passed'] and c['train_episodes'] == 300 and c['policy_version'] == bundle.version
    assert c['success'] >= 0.75 and c['collision'] <= 0.15
    hard = gate(1.01, 0.0, wait=100)
    assert hard.due(300) and not hard.check(bundle, episodes=300)
    # the next check waits for 100 more training episodes
    assert not hard.due(399) and hard.due(400)
    # the same weights give the same rates: seeded, deterministic
    assert hard.checks[0]['success'] == c['success']


def test_a_policy_that_drives_straight_fails():
    bundle = load_policy(SHIPPED)[0]
    zeros = dataclasses.replace(bundle, tensors={k: v * 0 for k, v in bundle.tensors.items()})
    g = gate(0.5, 0.5)
    assert not g.check(zeros, episodes=100)
    assert g.checks[0]['success'] < 0.5


def test_without_validation_episodes_the_gate_lets_the_windows_decide():
    g = gate(0.95, 0.03, episodes=0)
    assert not g.enabled and g.check(None, episodes=0) and not g.checks


def test_weights_of_another_observation_are_refused():
    bundle = load_policy(SHIPPED)[0]
    other = ValidationGate(0.5, 0.5, 5, 10, ObservationConfig(sectors=12), TaskConfig())
    with pytest.raises(WeightsError, match='layout'):
        other.check(bundle, episodes=0)
