"""The trainer's core: transitions in, gradient updates, policy weights and checkpoints out.

Off-policy algorithms (SAC; TD3 and DDPG share the interface) learn from a replay buffer
once `learning_starts` transitions have arrived, keeping `updates_per_step` gradient
updates per received transition (the update-to-data ratio). Per-publisher sequence numbers
are tracked to count lost transitions.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.networks import describe
from rl_nav_agent.replay_buffer import ReplayBuffer
from rl_nav_agent.sac import SAC, SACConfig
from rl_nav_agent.weights import PolicyBundle, export_actor

CHECKPOINT_FORMAT = 1


@dataclass(frozen=True)
class LearnerConfig:
    algorithm: str = 'sac'
    buffer_size: int = 300_000
    learning_starts: int = 2_000
    updates_per_step: float = 1.0      # update-to-data ratio
    batch_size: int = 256
    hidden: tuple = (256, 256)
    gamma: float = 0.99
    tau: float = 0.005
    lr: float = 3e-4
    seed: int = 0
    n_steps: int = 2048                # on-policy: transitions per update
    epochs: int = 10                   # PPO passes over a rollout
    minibatch_size: int = 64           # PPO minibatch


class SequenceTracker:
    """Counts messages missing from each publisher's sequence (gaps), and restarts."""

    def __init__(self):
        self.last = {}
        self.lost = 0
        self.restarts = 0

    def see(self, publisher: str, sequence: int):
        last = self.last.get(publisher)
        if last is not None:
            if sequence > last + 1:
                self.lost += sequence - last - 1
            elif sequence <= last:        # the publisher restarted its count
                self.restarts += 1
        self.last[publisher] = sequence


ON_POLICY = {'ppo', 'a2c', 'reinforce'}


def usable(obs_dim: int, act_dim: int, obs, act, reward, next_obs, log_prob=0.0):
    """Arrays of a transition if their shapes fit and every value is finite, else None."""
    obs, next_obs = np.asarray(obs, np.float32), np.asarray(next_obs, np.float32)
    act = np.asarray(act, np.float32)
    if (obs.shape != (obs_dim,) or next_obs.shape != (obs_dim,) or act.shape != (act_dim,)
            or not np.isfinite(reward) or not np.isfinite(log_prob)
            or not (np.all(np.isfinite(obs)) and np.all(np.isfinite(next_obs))
                    and np.all(np.isfinite(act)))):
        return None
    return obs, act, next_obs


def make_algorithm(cfg: LearnerConfig, obs_dim: int, act_dim: int):
    if cfg.algorithm in ON_POLICY:
        from rl_nav_agent.a2c import A2C
        from rl_nav_agent.policy_gradient import PGConfig
        from rl_nav_agent.ppo import PPO
        from rl_nav_agent.reinforce import Reinforce
        cls = {'ppo': PPO, 'a2c': A2C, 'reinforce': Reinforce}[cfg.algorithm]
        return cls(obs_dim, act_dim, PGConfig(hidden=tuple(cfg.hidden), lr=cfg.lr,
                                              gamma=cfg.gamma, n_steps=cfg.n_steps,
                                              epochs=cfg.epochs,
                                              minibatch_size=cfg.minibatch_size),
                   seed=cfg.seed)
    if cfg.algorithm == 'sac':
        return SAC(obs_dim, act_dim, SACConfig(hidden=tuple(cfg.hidden), actor_lr=cfg.lr,
                                               critic_lr=cfg.lr, alpha_lr=cfg.lr,
                                               gamma=cfg.gamma, tau=cfg.tau,
                                               batch_size=cfg.batch_size), seed=cfg.seed)
    if cfg.algorithm == 'td3':
        from rl_nav_agent.td3 import TD3, TD3Config
        return TD3(obs_dim, act_dim, TD3Config(hidden=tuple(cfg.hidden), actor_lr=cfg.lr,
                                               critic_lr=cfg.lr, gamma=cfg.gamma, tau=cfg.tau,
                                               batch_size=cfg.batch_size), seed=cfg.seed)
    if cfg.algorithm == 'ddpg':
        from rl_nav_agent.ddpg import DDPG, DDPGConfig
        return DDPG(obs_dim, act_dim, DDPGConfig(hidden=tuple(cfg.hidden), gamma=cfg.gamma,
                                                 tau=cfg.tau, batch_size=cfg.batch_size),
                    seed=cfg.seed)
    raise ValueError(f"parameter algorithm: '{cfg.algorithm}' is not one of sac, td3, ddpg, "
                     'ppo, a2c, reinforce')


class Learner:
    def __init__(self, cfg: LearnerConfig, obs_dim: int, act_dim: int):
        self.cfg, self.obs_dim, self.act_dim = cfg, obs_dim, act_dim
        self.algo = make_algorithm(cfg, obs_dim, act_dim)
        self.buffer = ReplayBuffer(obs_dim, act_dim, cfg.buffer_size, seed=cfg.seed)
        self.sequences = SequenceTracker()
        self.env_steps = 0
        self.rejected = 0
        self.version = 0
        self.last_stats = {}
        self._rate = (time.monotonic(), 0)
        self.updates_per_second = 0.0

    @property
    def updates(self) -> int:
        return self.algo.updates

    def add(self, publisher: str, sequence: int, obs, act, reward: float, next_obs,
            terminated: bool, truncated: bool = False, policy_version: int = 0,
            log_prob: float = float('nan')) -> bool:
        """Store a transition; False (and counted) if its shape or values are unusable.
        Off-policy learning ignores truncated (it bootstraps), the version and log-prob."""
        self.sequences.see(publisher, sequence)
        arrays = usable(self.obs_dim, self.act_dim, obs, act, reward, next_obs)
        if arrays is None:
            self.rejected += 1
            return False
        obs, act, next_obs = arrays
        self.buffer.add(obs, act, reward, next_obs, terminated)
        self.env_steps += 1
        return True

    def updates_due(self) -> int:
        if self.env_steps < self.cfg.learning_starts or len(self.buffer) == 0:
            return 0
        target = int((self.env_steps - self.cfg.learning_starts + 1) * self.cfg.updates_per_step)
        return max(target - self.updates, 0)

    def sample(self) -> dict:
        return self.buffer.sample(self.cfg.batch_size)

    def update(self, n: int) -> int:
        for _ in range(n):
            self.update_on(self.sample())
        return n

    def update_on(self, batch: dict):
        self.last_stats = self.algo.update(batch)
        now = time.monotonic()
        t0, u0 = self._rate
        if now - t0 >= 2.0:
            self.updates_per_second = (self.updates - u0) / (now - t0)
            self._rate = (now, self.updates)

    def policy(self) -> PolicyBundle:
        self.version += 1
        actor = self.algo.actor
        network = describe(actor, self.obs_dim, self.cfg.hidden, 'relu')
        return export_actor(actor, self.version, self.cfg.algorithm, network, self.obs_dim,
                            self.act_dim, gradient_steps=self.updates,
                            env_steps=self.env_steps)

    # ---- checkpoints ----------------------------------------------------------------
    def state(self) -> dict:
        return {'format': CHECKPOINT_FORMAT, 'algorithm': self.cfg.algorithm,
                'obs_dim': self.obs_dim, 'act_dim': self.act_dim,
                'network': describe(self.algo.actor, self.obs_dim, self.cfg.hidden, 'relu'),
                'algo': self.algo.state_dict(), 'env_steps': self.env_steps,
                'version': self.version, 'lost': self.sequences.lost}

    @staticmethod
    def policy_from_state(state: dict) -> PolicyBundle:
        """The actor stored in a checkpoint, as the bundle agents load."""
        tensors = {k: v.numpy().astype(np.float32) for k, v in state['algo']['actor'].items()}
        rms = state['algo'].get('obs_rms')
        return PolicyBundle(int(state['version']), state['algorithm'], state['network'],
                            int(state['obs_dim']), int(state['act_dim']), tensors,
                            obs_mean=None if not rms else np.asarray(rms['mean'], np.float32),
                            obs_var=None if not rms else np.asarray(rms['var'], np.float32),
                            gradient_steps=int(state['algo']['updates']),
                            env_steps=int(state['env_steps']))

    def restore(self, state: dict):
        for key, mine in (('algorithm', self.cfg.algorithm), ('obs_dim', self.obs_dim),
                          ('act_dim', self.act_dim)):
            if state.get(key) != mine:
                raise ValueError(f'checkpoint {key} is {state.get(key)!r}, this trainer '
                                 f'runs {mine!r}')
        self.algo.load_state_dict(state['algo'])
        self.env_steps = int(state['env_steps'])
        self.version = int(state['version'])
        self.sequences.lost = int(state.get('lost', 0))


class OnPolicyLearner:
    """PPO / A2C / REINFORCE: learns only from transitions of the current policy version
    (others are dropped and counted), one update per `n_steps` transitions, after which
    a new version is published."""

    def __init__(self, cfg: LearnerConfig, obs_dim: int, act_dim: int):
        from rl_nav_agent.rollout_buffer import RolloutBuffer
        self.cfg, self.obs_dim, self.act_dim = cfg, obs_dim, act_dim
        self.algo = make_algorithm(cfg, obs_dim, act_dim)
        self.buffer = RolloutBuffer(cfg.n_steps)
        self.sequences = SequenceTracker()
        self.env_steps = 0
        self.rejected = 0
        self.dropped = 0
        self.version = 0
        self.last_stats = {}
        self.updates_per_second = 0.0

    @property
    def updates(self) -> int:
        return self.algo.updates

    def add(self, publisher: str, sequence: int, obs, act, reward: float, next_obs,
            terminated: bool, truncated: bool = False, policy_version: int = 0,
            log_prob: float = float('nan')) -> bool:
        self.sequences.see(publisher, sequence)
        arrays = usable(self.obs_dim, self.act_dim, obs, act, reward, next_obs, log_prob)
        if arrays is None:
            self.rejected += 1
            return False
        obs, act, next_obs = arrays
        self.env_steps += 1
        if policy_version != self.version:      # another policy's data: not usable here
            self.dropped += 1
            return True
        self.buffer.add(publisher, obs, act, log_prob, reward, next_obs, terminated,
                        truncated)
        return True

    def updates_due(self) -> int:
        return 1 if self.buffer.full() else 0

    def update(self, n: int = 1) -> int:
        if not self.buffer.full():
            return 0
        start = time.monotonic()
        before = self.algo.updates
        self.last_stats = self.algo.update(list(self.buffer.segments()))
        self.buffer.clear()
        self.updates_per_second = (self.algo.updates - before) / max(
            time.monotonic() - start, 1e-9)
        return 1

    def policy(self) -> PolicyBundle:
        self.version += 1
        self.buffer.clear()                     # data of older versions is now stale
        actor = self.algo.actor
        network = describe(actor, self.obs_dim, self.cfg.hidden, 'tanh')
        rms = self.algo.obs_rms
        return export_actor(actor, self.version, self.cfg.algorithm, network, self.obs_dim,
                            self.act_dim, gradient_steps=self.updates,
                            env_steps=self.env_steps,
                            obs_mean=None if rms is None else rms.mean.astype(np.float32),
                            obs_var=None if rms is None else rms.var.astype(np.float32),
                            obs_clip=10.0 if rms is None else rms.clip)

    def state(self) -> dict:
        return {'format': CHECKPOINT_FORMAT, 'algorithm': self.cfg.algorithm,
                'obs_dim': self.obs_dim, 'act_dim': self.act_dim,
                'network': describe(self.algo.actor, self.obs_dim, self.cfg.hidden, 'tanh'),
                'algo': self.algo.state_dict(), 'env_steps': self.env_steps,
                'version': self.version, 'lost': self.sequences.lost}

    restore = Learner.restore


def make_learner(cfg: LearnerConfig, obs_dim: int, act_dim: int):
    if cfg.algorithm in ON_POLICY:
        return OnPolicyLearner(cfg, obs_dim, act_dim)
    return Learner(cfg, obs_dim, act_dim)
