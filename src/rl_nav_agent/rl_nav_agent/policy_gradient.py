"""The policy-gradient family's shared machinery (PPO, A2C, REINFORCE with a baseline):
a Gaussian actor and a value critic trained by one Adam, running observation
normalisation, and rollouts turned into (observation, action, old log-prob, advantage,
return) arrays with GAE. Subclasses define the loss and how many passes to make.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from rl_nav_agent.networks import GaussianActor, ValueNetwork
from rl_nav_agent.normalizer import RunningMeanStd
from rl_nav_agent.rollout_buffer import gae


@dataclass(frozen=True)
class PGConfig:
    hidden: tuple = (64, 64)
    lr: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    n_steps: int = 2048            # transitions per update (all robots together)
    epochs: int = 10
    minibatch_size: int = 64
    clip: float = 0.2              # PPO only
    vf_coef: float = 0.5
    ent_coef: float = 0.0
    max_grad_norm: float = 0.5
    normalize_obs: bool = True


class PolicyGradient:
    off_policy = False
    algorithm = 'policy_gradient'

    def __init__(self, obs_dim: int, act_dim: int, cfg: PGConfig = PGConfig(), seed: int = 0):
        torch.manual_seed(seed)
        self.cfg = cfg
        self.rng = np.random.default_rng(seed)
        self.actor = GaussianActor(obs_dim, act_dim, cfg.hidden, 'tanh')
        self.critic = ValueNetwork(obs_dim, cfg.hidden, 'tanh')
        self.opt = torch.optim.Adam(list(self.actor.parameters())
                                    + list(self.critic.parameters()), lr=cfg.lr, eps=1e-5)
        self.obs_rms = RunningMeanStd(obs_dim) if cfg.normalize_obs else None
        self.updates = 0          # gradient steps
        self.iterations = 0       # rollouts consumed

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        return self.obs_rms.normalise(obs) if self.obs_rms is not None else obs

    def prepare(self, segments) -> dict:
        """GAE over each robot's segment with the current critic; stacked tensors."""
        parts = []
        for _, seg in segments:
            obs, nxt = self.normalise(seg['obs']), self.normalise(seg['next_obs'])
            with torch.no_grad():
                v = self.critic(torch.from_numpy(obs)).numpy()
                v_next = self.critic(torch.from_numpy(nxt)).numpy()
            adv, ret = gae(seg['rew'], v, v_next, seg['terminated'], seg['truncated'],
                           self.cfg.gamma, self.cfg.gae_lambda)
            parts.append((obs, seg['act'], seg['log_prob'], adv, ret, seg['obs']))
        obs, act, logp, adv, ret, raw = (np.concatenate(x) for x in zip(*parts))
        return {'obs': torch.from_numpy(obs), 'act': torch.from_numpy(act),
                'log_prob': torch.from_numpy(logp), 'adv': torch.from_numpy(adv).float(),
                'ret': torch.from_numpy(ret).float(), 'raw_obs': raw}

    def loss(self, mb) -> tuple[torch.Tensor, dict]:
        raise NotImplementedError

    def passes(self, n: int):
        """Minibatch index arrays for one update over n samples."""
        raise NotImplementedError

    def update(self, segments) -> dict:
        data = self.prepare(segments)
        n = len(data['adv'])
        stats = {}
        for idx in self.passes(n):
            mb = {k: v[idx] for k, v in data.items() if k != 'raw_obs'}
            loss, stats = self.loss(mb)
            self.opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(list(self.actor.parameters())
                                           + list(self.critic.parameters()),
                                           self.cfg.max_grad_norm)
            self.opt.step()
            self.updates += 1
        if self.obs_rms is not None:      # statistics for the next policy version
            self.obs_rms.update(data['raw_obs'])
        self.iterations += 1
        return stats

    def value_and_entropy(self, mb):
        dist = self.actor.distribution(mb['obs'])
        logp = dist.log_prob(mb['act']).sum(-1)
        value = self.critic(mb['obs'])
        return logp, value, dist.entropy().sum(-1).mean()

    def state_dict(self) -> dict:
        return {'actor': self.actor.state_dict(), 'critic': self.critic.state_dict(),
                'opt': self.opt.state_dict(), 'updates': self.updates,
                'iterations': self.iterations,
                'obs_rms': self.obs_rms.state() if self.obs_rms else None}

    def load_state_dict(self, state: dict):
        self.actor.load_state_dict(state['actor'])
        self.critic.load_state_dict(state['critic'])
        self.opt.load_state_dict(state['opt'])
        self.updates, self.iterations = int(state['updates']), int(state['iterations'])
        if self.obs_rms is not None and state.get('obs_rms'):
            self.obs_rms.load(state['obs_rms'])
