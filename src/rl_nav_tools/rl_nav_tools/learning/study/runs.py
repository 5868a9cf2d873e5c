"""One run of the study: a variant (algorithm, HER or not, dense or sparse reward) trained
in the core for a fixed budget with the trainer's own parameter table, evaluated on held-out
seeds along the way. Parameters are trainer_node's names, so that what the search finds is
what `trainer_node --params-file` loads."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from rl_nav_agent.nodes.agent_params import PARAMS as AGENT, observation_config, task_config
from rl_nav_agent.nodes.trainer_params import PARAMS as TRAINER, learner_config
from rl_nav_agent.training.learner import ALGORITHMS, OFF_POLICY
from rl_nav_common.param_table import check_values, defaults
from rl_nav_tools.learning.core_training import train
from rl_nav_tools.learning.demonstrations import expert_transitions


@dataclass(frozen=True)
class Variant:
    algorithm: str
    her: bool = False
    reward: str = 'dense'

    @property
    def name(self) -> str:
        return f"{self.algorithm}{'+her' if self.her else ''} ({self.reward})"


def variants(algorithms=ALGORITHMS, rewards=('dense', 'sparse')) -> list[Variant]:
    """Every algorithm with each reward, and the off-policy ones with HER as well."""
    out = []
    for reward in rewards:
        for algorithm in algorithms:
            out.append(Variant(algorithm, False, reward))
            if algorithm in OFF_POLICY:
                out.append(Variant(algorithm, True, reward))
    return out


# what a run changes from the trainer's defaults, whatever is tuned: the core trains one
# robot, so the update ratio and rollout sizes of make demo's many-robot runs are scaled
BASE = {'hidden': [128, 128], 'updates_per_step': 0.42, 'learning_starts': 2000,
        'n_steps': 1024, 'minibatch_size': 64, 'batch_size': 256}


def trainer_params(variant: Variant, tuned: dict | None = None, seed: int = 0) -> dict:
    """trainer_node's full parameter table for a variant (checked like the node checks)."""
    p = defaults(TRAINER)
    p.update(BASE, **(tuned or {}))
    # with HER the n-step returns stay (what trainer_node does with her:=true): the agent's
    # own transitions are n-step, their relabelled copies one-step. Forcing one-step returns
    # on HER alone cost TD3 + HER 46-79 points at 20,000 steps (docs/EXPERIMENTS.md)
    p.update(algorithm=variant.algorithm, her=variant.her, seed=seed)
    check_values(p, TRAINER)
    return p


def agent_params(variant: Variant) -> dict:
    """agent_node's parameter table for a variant: its reward (HER relabels with the
    layouts the agent's transitions carry)."""
    agent = defaults(AGENT)
    agent.update(reward=variant.reward)
    check_values(agent, AGENT)
    return agent


def run(variant: Variant, seed: int, steps: int, eval_every: int, eval_episodes: int,
        tuned: dict | None = None, on_point=None, demonstrations: int = 0,
        probe=None) -> list[dict]:
    """The evaluation curve: [{'steps', 'success', 'collision', ...}] every eval_every
    steps and at the end (the final policy). demonstrations: expert episodes given to an
    off-policy learner first, as make demo gives them (training seeds of their own, the
    expert's actions with noise 0.1, in the variant's reward); on-policy variants get none.
    probe: core_training.train's (more figures for each point)."""
    torch.set_num_threads(1)
    p = trainer_params(variant, tuned, seed)
    agent = agent_params(variant)
    obs_cfg, task_cfg = observation_config(agent), task_config(agent)
    demos = []
    if demonstrations and variant.algorithm in OFF_POLICY:
        demos = list(expert_transitions(demonstrations, 1000 + seed, 0.1, obs_cfg=obs_cfg,
                                        task_cfg=task_cfg))
    _, curve = train(learner_config(p), steps, obs_cfg, seed=seed,
                     eval_every=eval_every, eval_episodes=eval_episodes,
                     task_cfg=task_cfg, on_point=on_point, demonstrations=demos, probe=probe)
    return curve
