"""Expert labels on the learner's own states: an extra actor loss toward the action a
map-aware expert would take in the states the policy visited (DAgger's labels, Ross et al.
2011, used as a regulariser of the reinforcement learner as in Nair et al. 2018), with
their Q filter: a row counts only where the critic values the expert's action above the
actor's own,

    loss_actor += w * mean|Q(s, pi(s))| * mean_labelled [Q(s, a_E) > Q(s, mu(s))] ||mu(s) - a_E||^2

mu(s) is the actor's deterministic action, a_E the expert's (`expert_act`, NaN where the
row has none); mean|Q| (no gradient) makes w independent of the reward scale, as in bc.py.
The filter lets the policy keep what it learned better than the expert, and stops the
cloning where the expert's map knowledge cannot be read from the observation.
"""

from __future__ import annotations

import torch


def expert_label_loss(actor, critic, batch: dict,
                      q_pi: torch.Tensor) -> tuple[torch.Tensor, float]:
    """(loss, share of labelled rows the filter kept); (0, 0) without labels or weight."""
    weight = float(batch.get('expert_weight', 0.0))
    labels = batch.get('expert_act')
    if weight <= 0.0 or labels is None:
        return torch.zeros(()), 0.0
    rows = torch.isfinite(labels).all(dim=1)
    if not bool(rows.any()):
        return torch.zeros(()), 0.0
    obs, target = batch['obs'][rows], labels[rows]
    mu = actor.deterministic(obs)
    keep = torch.ones(len(obs), dtype=torch.bool)
    if batch.get('expert_q_filter', True):
        with torch.no_grad():
            both = critic(torch.cat([obs, obs]), torch.cat([target, mu.detach()]))
            if both.dim() == 3:                      # quantile critics: their mean
                both = both.mean(-1)
            q = both.min(dim=0).values
            keep = q[:len(obs)] > q[len(obs):]
    if not bool(keep.any()):
        return torch.zeros(()), 0.0
    mse = (((mu - target) ** 2).sum(-1) * keep).sum() / len(obs)
    return weight * q_pi.detach().abs().mean() * mse, float(keep.float().mean())
