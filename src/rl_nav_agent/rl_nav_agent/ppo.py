"""PPO with the clipped surrogate (Schulman et al. 2017), as in CleanRL's ppo_continuous:
GAE advantages normalised per minibatch, clipped ratio objective, value loss, entropy
bonus, gradient-norm clipping, `epochs` passes over shuffled minibatches."""

from __future__ import annotations

import torch

from rl_nav_agent.policy_gradient import PolicyGradient


def clipped_surrogate(ratio: torch.Tensor, adv: torch.Tensor, clip: float) -> torch.Tensor:
    """min(r A, clip(r, 1 - eps, 1 + eps) A), per sample (to be maximised)."""
    return torch.min(ratio * adv, torch.clamp(ratio, 1 - clip, 1 + clip) * adv)


class PPO(PolicyGradient):
    algorithm = 'ppo'

    def passes(self, n: int):
        for _ in range(self.cfg.epochs):
            order = self.rng.permutation(n)
            for start in range(0, n, self.cfg.minibatch_size):
                yield order[start:start + self.cfg.minibatch_size]

    def loss(self, mb):
        logp, value, entropy = self.value_and_entropy(mb)
        adv = mb['adv']
        adv = (adv - adv.mean()) / (adv.std(unbiased=False) + 1e-8)
        ratio = torch.exp(logp - mb['log_prob'])
        policy_loss = -clipped_surrogate(ratio, adv, self.cfg.clip).mean()
        value_loss = 0.5 * ((value - mb['ret']) ** 2).mean()
        loss = policy_loss + self.cfg.vf_coef * value_loss - self.cfg.ent_coef * entropy
        with torch.no_grad():
            clip_frac = ((ratio - 1).abs() > self.cfg.clip).float().mean().item()
            approx_kl = ((ratio - 1) - torch.log(ratio)).mean().item()
        return loss, {'policy_loss': policy_loss.item(), 'value_loss': value_loss.item(),
                      'entropy': entropy.item(), 'clip_fraction': clip_frac,
                      'approx_kl': approx_kl}
