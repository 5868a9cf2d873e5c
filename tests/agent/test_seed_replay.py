"""Replaying failed training seeds (core/seed_replay.py) and the agent's episode schedule
that draws from it (core/session.EpisodeSchedule)."""

import itertools

import numpy as np
import pytest

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.seed_replay import FailedSeedReplay
from rl_nav_agent.core.session import EpisodeSchedule


def fresh_counter():
    counter = itertools.count(1000)
    return lambda: next(counter)


def test_failures_come_back_until_solved_and_successes_never_do():
    replay = FailedSeedReplay(1.0, np.random.default_rng(0))
    fresh = fresh_counter()
    replay.record(7, outcomes.COLLISION)
    replay.record(8, outcomes.GOAL)          # solved at once: never replayed
    replay.record(9, outcomes.ABORTED)       # says nothing
    assert list(replay.pool) == [7]
    assert replay.draw(fresh) == 7 and replay.replayed == 1
    replay.record(7, outcomes.GOAL)
    assert not replay.pool and replay.solved == 1
    assert replay.draw(fresh) == 1000        # an empty pool: fresh seeds


def test_a_seed_is_given_up_on_after_max_replays_and_the_pool_is_bounded():
    replay = FailedSeedReplay(1.0, np.random.default_rng(0), pool_size=3, max_replays=2)
    fresh = fresh_counter()
    replay.record(5, outcomes.TIMEOUT)
    for _ in range(2):
        assert replay.draw(fresh) == 5
        replay.record(5, outcomes.TIMEOUT)
    assert 5 not in replay.pool and replay.draw(fresh) == 1000
    for seed in (1, 2, 3, 4):
        replay.record(seed, outcomes.COLLISION)
    assert list(replay.pool) == [2, 3, 4]     # the oldest left


@pytest.mark.parametrize('probability', [0.0, 0.3])
def test_the_replay_share_follows_the_probability(probability):
    replay = FailedSeedReplay(probability, np.random.default_rng(1), pool_size=1000,
                              max_replays=1000)
    fresh = fresh_counter()
    for seed in range(50):
        replay.record(seed, outcomes.COLLISION)
    drawn = [replay.draw(fresh) for _ in range(2000)]
    share = sum(seed < 50 for seed in drawn) / len(drawn)
    assert share == pytest.approx(probability, abs=0.04)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match='probability'):
        FailedSeedReplay(1.5, np.random.default_rng(0))
    with pytest.raises(ValueError, match='pool_size'):
        FailedSeedReplay(0.5, np.random.default_rng(0), pool_size=0)


def test_the_schedule_replays_failed_training_seeds_but_never_given_ones():
    replay = FailedSeedReplay(1.0, np.random.default_rng(0))
    drawn = EpisodeSchedule([], 0, np.random.default_rng(0), 1_000_000, replay)
    first = drawn.next_seed()
    drawn.finished(first, outcomes.COLLISION)
    assert drawn.next_seed() == first and drawn.done == 1
    drawn.finished(None, outcomes.COLLISION)    # an episode without a reset: no seed
    assert list(replay.pool) == [first]
    given = EpisodeSchedule([5, 6], 0, np.random.default_rng(0), 1_000_000,
                            FailedSeedReplay(1.0, np.random.default_rng(0)))
    given.finished(given.next_seed(), outcomes.COLLISION)
    assert given.next_seed() == 6 and given.replay is None
