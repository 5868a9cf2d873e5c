"""PPO with the clipped surrogate (Schulman et al. 2017), as in CleanRL's
ppo_continuous_action: GAE advantages normalised per minibatch, the clipped ratio objective,
the value loss clipped around the old values (`clip_vloss`), an entropy bonus,
gradient-norm clipping, `epochs` passes over shuffled minibatches, and (policy_gradient.py)
orthogonal initialisation, optional learning-rate annealing and `target_kl` early stopping.

  L_clip = E[min(r A, clip(r, 1 - eps, 1 + eps) A)],   r = pi(a|s) / pi_old(a|s)
  L_v    = 0.5 E[max((V - R)^2, (V_old + clip(V - V_old, -eps, eps) - R)^2)]
"""

from __future__ import annotations

import torch

from rl_nav_agent.algorithms.policy_gradient import PolicyGradient


def clipped_surrogate(ratio: torch.Tensor, adv: torch.Tensor, clip: float) -> torch.Tensor:
    """min(r A, clip(r, 1 - eps, 1 + eps) A), per sample (to be maximised)."""
    return torch.min(ratio * adv, torch.clamp(ratio, 1 - clip, 1 + clip) * adv)


class PPO(PolicyGradient):
    algorithm = 'ppo'

    def minibatch_epochs(self, n: int):
        for _ in range(self.cfg.epochs):
            order = self.rng.permutation(n)
            yield [order[start:start + self.cfg.minibatch_size]
                   for start in range(0, n, self.cfg.minibatch_size)]

    def loss(self, mb):
        logp, value, entropy = self.value_and_entropy(mb)
        adv = mb['adv']
        adv = (adv - adv.mean()) / (adv.std(unbiased=False) + 1e-8)
        ratio = torch.exp(logp - mb['log_prob'])
        policy_loss = -clipped_surrogate(ratio, adv, self.cfg.clip).mean()
        value_loss = (value - mb['ret']) ** 2
        if self.cfg.clip_vloss:
            clipped = mb['value'] + torch.clamp(value - mb['value'], -self.cfg.clip,
                                                self.cfg.clip)
            value_loss = torch.max(value_loss, (clipped - mb['ret']) ** 2)
        value_loss = 0.5 * value_loss.mean()
        loss = policy_loss + self.cfg.vf_coef * value_loss - self.cfg.ent_coef * entropy
        with torch.no_grad():
            clip_frac = ((ratio - 1).abs() > self.cfg.clip).float().mean().item()
            approx_kl = ((ratio - 1) - torch.log(ratio)).mean().item()
        return loss, {'policy_loss': policy_loss.item(), 'value_loss': value_loss.item(),
                      'entropy': entropy.item(), 'clip_fraction': clip_frac,
                      'approx_kl': approx_kl}
