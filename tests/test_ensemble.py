"""core_training.Ensemble: policies acting as one through evaluate() (the mean of their mean
actions; benchmarks/sample_efficiency.py --ensemble)."""

import numpy as np
import pytest

from rl_nav_tools.core_training import Ensemble, evaluate


class Fixed:
    def __init__(self, action):
        self.action = np.asarray(action, np.float32)

    def act(self, obs, deterministic=False):
        return self.action, 0.0, self.action


def test_the_ensemble_acts_with_the_mean_of_its_members_mean_actions():
    ensemble = Ensemble([Fixed((1.0, 0.5)), Fixed((0.0, -0.5)), Fixed((0.5, 0.6))])
    np.testing.assert_allclose(ensemble.act(np.zeros(3))[0], (0.5, 0.2), rtol=1e-6)
    with pytest.raises(ValueError, match='mean action'):
        ensemble.act(np.zeros(3), deterministic=False)
    with pytest.raises(ValueError, match='at least one'):
        Ensemble([])


def test_an_ensemble_of_standing_still_times_out_in_evaluate():
    # v = min at action -1: the robot never moves, so it neither arrives nor collides
    rates = evaluate(Ensemble([Fixed((-1.0, 0.0)), Fixed((-1.0, 0.0))]), 2)
    assert rates == {'success': 0.0, 'collision': 0.0}
