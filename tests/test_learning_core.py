"""The default learning configuration, in the core (no ROS): a seeded, short SAC run on the
navigation task must learn to reach goals on held-out seeds. It fails if the default
regresses badly (with one-step returns, the previous default, the same budget reaches about
0 %: see docs/LEARNING.md's ablation table)."""

import torch

from rl_nav_agent.nodes.trainer_params import PARAMS
from rl_nav_agent.training.learner import LearnerConfig
from rl_nav_tools.core_training import train

DEFAULTS = {p.name: p.default for p in PARAMS}


def test_default_sac_reaches_held_out_goals_within_30k_steps():
    torch.set_num_threads(1)
    cfg = LearnerConfig(algorithm='sac', hidden=(128, 128), batch_size=256,
                        updates_per_step=0.42, learning_starts=2000, seed=0,
                        n_step=DEFAULTS['n_step'], gamma=DEFAULTS['gamma'],
                        lr=DEFAULTS['learning_rate'], tau=DEFAULTS['tau'])
    _, curve = train(cfg, 30_000, seed=0, eval_episodes=20)
    final = curve[-1]
    assert final['updates'] > 11_000
    assert final['success'] >= 0.25, final      # 0.75 when written (n_step 5, seed 0)


def test_expert_demonstrations_lift_early_learning():
    """make demo's demonstrations (200 expert episodes, the trainer's demo_fraction) at a
    budget where learning alone is far from done: a floor that the same run without
    demonstrations does not reach (docs/LEARNING.md: 60 % against 42 % at 20k steps)."""
    from rl_nav_tools.demonstrations import expert_transitions
    torch.set_num_threads(1)

    def final_success(demos: int) -> float:
        cfg = LearnerConfig(algorithm='sac', hidden=(128, 128), batch_size=256,
                            updates_per_step=0.42, learning_starts=2000, seed=0,
                            n_step=DEFAULTS['n_step'], gamma=DEFAULTS['gamma'],
                            lr=DEFAULTS['learning_rate'], tau=DEFAULTS['tau'],
                            demo_fraction=DEFAULTS['demo_fraction'])
        records = list(expert_transitions(demos, seed=1000)) if demos else ()
        _, curve = train(cfg, 20_000, seed=0, eval_episodes=50, demonstrations=records)
        return curve[-1]['success']

    with_demos, without = final_success(200), final_success(0)
    assert with_demos >= 0.5 and with_demos >= without + 0.1, (with_demos, without)
