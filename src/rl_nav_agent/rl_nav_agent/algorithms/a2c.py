"""A2C (Mnih et al. 2016, synchronous): one gradient step per rollout on
-log pi(a|s) * A (GAE advantages), value loss and entropy bonus; no ratio, no clipping."""

from __future__ import annotations

import numpy as np

from rl_nav_agent.algorithms.policy_gradient import PolicyGradient


class A2C(PolicyGradient):
    algorithm = 'a2c'

    def minibatch_epochs(self, n: int):
        yield [np.arange(n)]

    def loss(self, mb):
        logp, value, entropy = self.value_and_entropy(mb)
        policy_loss = -(logp * mb['adv']).mean()
        value_loss = 0.5 * ((value - mb['ret']) ** 2).mean()
        loss = policy_loss + self.cfg.vf_coef * value_loss - self.cfg.ent_coef * entropy
        return loss, {'policy_loss': policy_loss.item(), 'value_loss': value_loss.item(),
                      'entropy': entropy.item()}
