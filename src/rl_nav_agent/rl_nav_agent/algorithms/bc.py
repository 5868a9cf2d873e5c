"""Behaviour cloning as an extra actor loss on demonstration rows (Nair et al. 2018; the
scale-free weighting of TD3+BC, Fujimoto & Gu 2021):

    loss_actor += w * mean|Q(s, pi(s))| * mean_demo || mu(s) - a_demo ||^2

mu(s) is the actor's deterministic action; mean|Q| (no gradient) makes w independent of the
reward scale. The learner sets w per minibatch (`bc_weight`, annealed to 0) and marks the
demonstration rows (`demo`); without them the term is 0.
"""

from __future__ import annotations

import torch


def bc_loss(actor, batch: dict, q_pi: torch.Tensor) -> torch.Tensor:
    weight = float(batch.get('bc_weight', 0.0))
    rows = batch.get('demo')
    if weight <= 0.0 or rows is None or not bool(rows.any()):
        return torch.zeros(())
    predicted = actor.deterministic(batch['obs'][rows])
    mse = ((predicted - batch['act'][rows]) ** 2).sum(-1).mean()
    return weight * q_pi.detach().abs().mean() * mse
