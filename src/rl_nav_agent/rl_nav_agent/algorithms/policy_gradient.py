"""The policy-gradient family's shared machinery (PPO, A2C, REINFORCE with a baseline;
TRPO and Q-Prop): a Gaussian actor and a value critic trained by one Adam, running observation
normalisation, and rollouts turned into (observation, action, old log-prob, old value,
advantage, return) arrays with GAE. Subclasses define the loss and the passes per epoch.

As in CleanRL's ppo_continuous_action (and stable-baselines3): orthogonal initialisation
(gain sqrt(2) on hidden layers, 0.01 on the policy head, 1 on the value head, zero biases;
`ortho_init`), learning-rate annealing to 0 over `total_iterations` rollouts when that is
given (the trainer runs open-ended, so 0 = constant), and early stopping of the epochs
once the approximate KL exceeds `target_kl` (None = never, CleanRL's default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from rl_nav_agent.algorithms.networks import GaussianActor, ValueNetwork, adam, seeded
from rl_nav_agent.algorithms.normalizer import RunningMeanStd
from rl_nav_agent.algorithms.rollout_buffer import gae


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
    ortho_init: bool = True
    clip_vloss: bool = True        # PPO only: clip the value change like the ratio
    total_iterations: int = 0      # anneal lr linearly to 0 over these rollouts (0: off)
    target_kl: float | None = None  # stop an update's epochs once approx_kl exceeds it
    max_kl: float = 0.01           # TRPO / Q-Prop: trust region, mean KL per step
    cg_iters: int = 10             # TRPO / Q-Prop: conjugate-gradient iterations
    cg_damping: float = 0.1        # TRPO / Q-Prop: added to the Fisher-vector products
    line_search_steps: int = 10    # TRPO / Q-Prop: backtracking steps tried
    line_search_shrink: float = 0.8  # TRPO / Q-Prop: step fraction per backtrack
    qprop_eta: str = 'conservative'  # Q-Prop: 'conservative' or 'aggressive'
    q_lr: float = 1e-3             # Q-Prop: critic learning rate
    q_updates: int = 500           # Q-Prop: critic minibatch updates per rollout
    q_batch_size: int = 256        # Q-Prop: critic minibatch
    q_buffer_size: int = 200_000   # Q-Prop: the critic's replay buffer
    tau: float = 0.005             # Q-Prop: Polyak factor of the critic's target


class PolicyGradient:
    algorithm = 'policy_gradient'

    def __init__(self, obs_dim: int, act_dim: int, cfg: PGConfig = PGConfig(), seed: int = 0):
        self.cfg = cfg
        self.rng = np.random.default_rng(seed)
        self.generator = torch.Generator().manual_seed(seed)   # ours, not torch's global
        with torch.random.fork_rng(devices=[]):
            self.actor = GaussianActor(obs_dim, act_dim, cfg.hidden, 'tanh')
            self.critic = ValueNetwork(obs_dim, cfg.hidden, 'tanh')
        if cfg.ortho_init:
            orthogonal_init(self.generator, self.actor.net, head_gain=0.01)
            orthogonal_init(self.generator, self.critic.net, head_gain=1.0)
        else:
            seeded(self.generator, self.actor, self.critic)
        self.opt = adam(list(self.actor.parameters()) + list(self.critic.parameters()),
                        cfg.lr, eps=1e-5)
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
            parts.append((obs, seg['act'], seg['log_prob'], v, adv, ret, seg['obs']))
        obs, act, logp, value, adv, ret, raw = (np.concatenate(x) for x in zip(*parts))
        return {'obs': torch.from_numpy(obs), 'act': torch.from_numpy(act),
                'log_prob': torch.from_numpy(logp), 'value': torch.from_numpy(value).float(),
                'adv': torch.from_numpy(adv).float(), 'ret': torch.from_numpy(ret).float(),
                'raw_obs': raw}

    def loss(self, mb) -> tuple[torch.Tensor, dict]:
        raise NotImplementedError

    def minibatch_epochs(self, n: int):
        """Per epoch, the minibatch index arrays of one update over n samples."""
        raise NotImplementedError

    def learning_rate(self) -> float:
        """CleanRL's annealing: lr * (1 - iteration / total_iterations), or constant."""
        if self.cfg.total_iterations <= 0:
            return self.cfg.lr
        return self.cfg.lr * max(1.0 - self.iterations / self.cfg.total_iterations, 0.0)

    def update(self, segments) -> dict:
        data = self.prepare(segments)
        n = len(data['adv'])
        for group in self.opt.param_groups:
            group['lr'] = self.learning_rate()
        stats, kls = {}, []
        for minibatches in self.minibatch_epochs(n):
            for idx in minibatches:
                mb = {k: v[idx] for k, v in data.items() if k != 'raw_obs'}
                loss, stats = self.loss(mb)
                self.opt.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(list(self.actor.parameters())
                                               + list(self.critic.parameters()),
                                               self.cfg.max_grad_norm)
                self.opt.step()
                self.updates += 1
                kls.append(stats.get('approx_kl', 0.0))
            if self.cfg.target_kl is not None and kls and kls[-1] > self.cfg.target_kl:
                stats['stopped_early'] = 1.0
                break
        with torch.no_grad():             # CleanRL's explained variance of the value fit
            value = self.critic(data['obs'])
            var = float(data['ret'].var())
            stats['explained_variance'] = (float('nan') if var == 0 else
                                           1.0 - float((data['ret'] - value).var()) / var)
        stats['learning_rate'] = self.opt.param_groups[0]['lr']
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


def orthogonal_init(generator: torch.Generator, net: torch.nn.Sequential, head_gain: float):
    """Orthogonal weights (gain sqrt(2), the last layer head_gain) and zero biases, drawn
    from generator."""
    layers = [m for m in net if isinstance(m, torch.nn.Linear)]
    with torch.no_grad():
        for k, layer in enumerate(layers):
            gain = head_gain if k == len(layers) - 1 else math.sqrt(2.0)
            torch.nn.init.orthogonal_(layer.weight, gain=gain, generator=generator)
            layer.bias.zero_()
