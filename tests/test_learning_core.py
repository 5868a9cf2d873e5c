"""The default learning configuration, in the core (no ROS): a seeded, short SAC run on the
navigation task must learn to reach goals on held-out seeds. It fails if the default
regresses badly (with one-step returns, the previous default, the same budget reaches about
0 %: see docs/EXPERIMENTS.md)."""

import concurrent.futures
import math
import multiprocessing

import torch

from rl_nav_agent.core.task import SPARSE_COLLISION_PENALTY
from rl_nav_agent.nodes.trainer_params import PARAMS
from rl_nav_agent.training.learner import LearnerConfig
from rl_nav_common.param_table import defaults
from rl_nav_tools.learning.core_training import train

DEFAULTS = defaults(PARAMS)
# the HER test: the sparse task's collision penalty, the budget, and the floor; the lidar
# sectors over the full circle, the observation it was measured with (with the default
# since, the front 270 degrees, the same budget gave 14 % with HER and 4 % without: HER
# still ahead, both below the floor)
# (20,000 steps and a floor of 20 % until 2026-12-18, 15,000 until 2026-12-22; shortened
# for CI time: at 10,000 and at 12,000 steps HER gives 12 %, SAC alone 4 %)
HER_PENALTY, HER_STEPS, HER_FLOOR = SPARSE_COLLISION_PENALTY, 10_000, 0.1
HER_FOV = 2 * math.pi
# the default configuration's budget, steps (20,000 until 2026-12-18, 15,000 until
# 2026-12-22; shortened for CI time: at 10,000, 60 % with demonstrations, 30 % without)
DEFAULT_STEPS = 10_000


def two_processes():
    """A pool of two fresh interpreters (spawned: no torch state forked) for two runs
    compared with each other."""
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=2, mp_context=multiprocessing.get_context('spawn'))


def demo_final_point(demos: int, steps: int = DEFAULT_STEPS) -> dict:
    """The final evaluation after `steps` with `demos` expert episodes (0 = none)."""
    from rl_nav_tools.learning.demonstrations import expert_transitions
    torch.set_num_threads(1)
    cfg = LearnerConfig(algorithm='sac', hidden=(128, 128), batch_size=256,
                        updates_per_step=0.42, learning_starts=2000, seed=0,
                        n_step=DEFAULTS['n_step'], gamma=DEFAULTS['gamma'],
                        learning_rate=DEFAULTS['learning_rate'], tau=DEFAULTS['tau'],
                        demo_fraction=DEFAULTS['demo_fraction'])
    records = list(expert_transitions(demos, seed=1000)) if demos else ()
    _, curve = train(cfg, steps, seed=0, eval_episodes=50, demonstrations=records)
    return curve[-1]


def test_the_default_configuration_learns_and_demonstrations_lift_it():
    """The trainer's defaults (SAC, 5-step returns) at make demo's update-to-data ratio,
    10k seeded steps, with and without make demo's demonstrations (200 expert episodes,
    the trainer's demo_fraction, 0.5), in two processes. Without them it must still reach
    held-out goals (30 % when written; one-step TD, the previous default, about 0 % at
    20k: docs/EXPERIMENTS.md); with them it must reach a floor of 50 % and 10 points above
    (60 % when written; 72 % and 20 % at 15k steps)."""
    with two_processes() as pool:
        with_demos, without = pool.map(demo_final_point, [200, 0])
    assert without['updates'] > 3_000          # (10k - 2k learning_starts) x 0.42
    assert without['success'] >= 0.1, without
    assert with_demos['success'] >= 0.5 and \
        with_demos['success'] >= without['success'] + 0.1, (with_demos, without)


def her_final_success(her: bool, steps: int = HER_STEPS) -> float:
    """Final held-out success of seeded SAC on the sparse-reward task, with HER (HER_K
    relabelled goals per transition) or without."""
    from rl_nav_agent.core.observation import ObservationConfig
    from rl_nav_agent.core.task import TaskConfig
    torch.set_num_threads(1)
    task = TaskConfig(reward='sparse', collision_penalty=HER_PENALTY)
    obs = ObservationConfig(fov=HER_FOV)
    cfg = LearnerConfig(algorithm='sac', hidden=(128, 128), batch_size=256,
                        updates_per_step=0.42, learning_starts=2000, seed=0, n_step=1,
                        gamma=DEFAULTS['gamma'], learning_rate=DEFAULTS['learning_rate'],
                        tau=DEFAULTS['tau'], her=her)
    _, curve = train(cfg, steps, obs, seed=0, eval_episodes=50, task_cfg=task)
    return curve[-1]['success']


def test_her_reaches_sparse_reward_goals_that_sac_alone_does_not():
    """The sparse reward of the HER study (0 at the goal, -1 a step, a collision penalty of
    100: with 10, crashing early beats wandering and neither run reaches a goal), one-step
    returns as in the HER paper: at 10,000 seeded steps SAC with HER (future, k = 4)
    reaches 14 % held-out success, SAC alone 4 % (2026-12-23, since no copy aims at a goal
    reached where its step starts, core/her.py; 12 % before). (Measured before that change:
    at 15,000 steps 24 % against 0 %, at 20,000 36 % against 0 %, at 30,000 8 % against 0 %,
    so HER's policy was far from stable; with 5-step returns SAC alone reached 36 % and HER
    28 % at 30,000 steps: docs/EXPERIMENTS.md; all with the full-circle sectors, HER_FOV.)
    The two runs go to two processes."""
    with two_processes() as pool:
        with_her, without = pool.map(her_final_success, [True, False])
    assert with_her >= HER_FLOOR and without < HER_FLOOR, (with_her, without)


if __name__ == '__main__':      # the figures the floors were set from, at a budget:
    import sys                  # python tests/test_learning_core.py [steps]
    budget = int(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_STEPS
    with two_processes() as pool:
        demo = list(pool.map(demo_final_point, [200, 0], [budget] * 2))
        her = list(pool.map(her_final_success, [True, False], [budget] * 2))
    print(f'{budget} steps: with demonstrations {demo[0]["success"]:.0%}, without '
          f'{demo[1]["success"]:.0%}; HER {her[0]:.0%}, SAC alone {her[1]:.0%}')
