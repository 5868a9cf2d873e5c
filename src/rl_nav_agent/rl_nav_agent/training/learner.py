"""The trainer's core: transitions in, gradient updates, policy weights and checkpoints out.

One spine (LearnerBase) owns what every learner does alike: validating transitions
(training.validation: shapes and finiteness), per-stream sequence numbers (lost
transitions; training.publishers: one stream per robot of each agent process), policy
versions, weights export and checkpoints. The trainer asks it
(`on_policy`, `take`, `updates_due`, `update`, `new_policy_version`) and never probes it.

- OffPolicyLearner (SAC, TD3, DDPG): a replay buffer; once `learning_starts` transitions
  have arrived it keeps `updates_per_step` gradient updates per received transition (the
  update-to-data ratio). Truncated transitions bootstrap; only `terminated` masks.
  Demonstrations (`demonstrate`, from bags) go to a buffer of their own: `demo_fraction`
  of every minibatch is drawn from it. With `normalize_observations` the buffers keep raw
  observations; a minibatch is scaled by the running statistics of the observations taken
  so far, and the published actor carries them (Policy.normalise), as on-policy ones do.
- OnPolicyLearner (PPO, A2C, REINFORCE): learns only from transitions of the current policy
  version (others are dropped and counted), one update per `n_steps` transitions, after
  which the trainer publishes a new version.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from rl_nav_agent.algorithms.networks import describe
from rl_nav_agent.algorithms.normalizer import RunningMeanStd
from rl_nav_agent.algorithms.nstep import NStep
from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer
from rl_nav_agent.algorithms.rollout_buffer import RolloutBuffer
from rl_nav_agent.core.her import HindsightRelabeller
from rl_nav_agent.core.weights import PolicyBundle, export_actor
from rl_nav_agent.training.publishers import SequenceTracker, stream_key
from rl_nav_agent.training.validation import usable

# HER's relabelled goals per transition (the future strategy, k = 4 as in the HER paper and
# stable-baselines3's n_sampled_goal)
HER_K = 4

CHECKPOINT_FORMAT = 1
OFF_POLICY = ('sac', 'td3', 'ddpg')
ON_POLICY = ('ppo', 'a2c', 'reinforce', 'trpo', 'qprop')
ALGORITHMS = OFF_POLICY + ON_POLICY


@dataclass(frozen=True)
class LearnerConfig:
    """What a learner is made with. Field names are trainer_node's parameter names
    (nodes/trainer_params.py builds it from them by name; a test holds the two together).
    HER relabels with each transition's own observation and
    reward layouts (core/her.py), so no agent parameter is copied here."""
    algorithm: str = 'sac'
    buffer_size: int = 300_000
    learning_starts: int = 2_000
    updates_per_step: float = 1.0      # update-to-data ratio
    batch_size: int = 256
    hidden: tuple = (256, 256)
    gamma: float = 0.99
    tau: float = 0.005
    learning_rate: float = 3e-4
    seed: int = 0
    n_steps: int = 2048                # on-policy: transitions per update
    epochs: int = 10                   # PPO passes over a rollout
    minibatch_size: int = 64           # PPO minibatch
    n_step: int = 1                    # off-policy: rewards summed per stored transition
    demo_fraction: float = 0.0         # off-policy: share of each minibatch from demonstrations
    max_kl: float = 0.01               # TRPO / Q-Prop trust region
    qprop_eta: str = 'conservative'    # Q-Prop control-variate variant
    q_updates: int = 500               # Q-Prop critic updates per rollout
    her: bool = False                  # off-policy: HER, HER_K relabelled goals a transition
    normalize_observations: bool = False   # off-policy: running mean / variance scaling


def make_algorithm(cfg: LearnerConfig, obs_dim: int, act_dim: int):
    """The algorithm object of cfg.algorithm (ValueError naming the known ones)."""
    hidden = tuple(cfg.hidden)
    if cfg.algorithm in ON_POLICY:
        from rl_nav_agent.algorithms.a2c import A2C
        from rl_nav_agent.algorithms.policy_gradient import PGConfig
        from rl_nav_agent.algorithms.ppo import PPO
        from rl_nav_agent.algorithms.qprop import QProp
        from rl_nav_agent.algorithms.reinforce import Reinforce
        from rl_nav_agent.algorithms.trpo import TRPO
        cls = {'ppo': PPO, 'a2c': A2C, 'reinforce': Reinforce, 'trpo': TRPO,
               'qprop': QProp}[cfg.algorithm]
        return cls(obs_dim, act_dim, PGConfig(
            hidden=hidden, lr=cfg.learning_rate, gamma=cfg.gamma, n_steps=cfg.n_steps,
            epochs=cfg.epochs, minibatch_size=cfg.minibatch_size, max_kl=cfg.max_kl,
            qprop_eta=cfg.qprop_eta, q_updates=cfg.q_updates,
            q_batch_size=cfg.batch_size, q_buffer_size=cfg.buffer_size, tau=cfg.tau),
            seed=cfg.seed)
    if cfg.algorithm == 'sac':
        from rl_nav_agent.algorithms.sac import SAC, SACConfig
        lr = cfg.learning_rate
        return SAC(obs_dim, act_dim, SACConfig(hidden=hidden, actor_lr=lr, critic_lr=lr,
                                               alpha_lr=lr, gamma=cfg.gamma, tau=cfg.tau,
                                               batch_size=cfg.batch_size), seed=cfg.seed)
    if cfg.algorithm == 'td3':
        from rl_nav_agent.algorithms.td3 import TD3, TD3Config
        return TD3(obs_dim, act_dim, TD3Config(hidden=hidden, actor_lr=cfg.learning_rate,
                                               critic_lr=cfg.learning_rate, gamma=cfg.gamma,
                                               tau=cfg.tau,
                                               batch_size=cfg.batch_size), seed=cfg.seed)
    if cfg.algorithm == 'ddpg':
        from rl_nav_agent.algorithms.ddpg import DDPG, DDPGConfig
        return DDPG(obs_dim, act_dim, DDPGConfig(hidden=hidden, actor_lr=cfg.learning_rate,
                                                 critic_lr=cfg.learning_rate, gamma=cfg.gamma,
                                                 tau=cfg.tau, batch_size=cfg.batch_size),
                    seed=cfg.seed)
    raise ValueError(f"parameter algorithm: '{cfg.algorithm}' is not one of "
                     f"{', '.join(ALGORITHMS)}")


class LearnerBase:
    on_policy = False
    activation = 'relu'                 # of the exported actor's hidden layers

    def __init__(self, cfg: LearnerConfig, obs_dim: int, act_dim: int):
        self.cfg, self.obs_dim, self.act_dim = cfg, obs_dim, act_dim
        self.algo = make_algorithm(cfg, obs_dim, act_dim)
        self.sequences = SequenceTracker()
        self.env_steps = 0
        self.rejected = 0               # malformed or non-finite: never stored
        self.dropped = 0                # well-formed but unusable here (stale policy)
        self.version = 0
        self.observation_layout = ''    # of the transitions learned from ('' = unknown)
        self.last_stats = {}
        self.updates_per_second = 0.0

    @property
    def updates(self) -> int:
        return self.algo.updates

    # ---- transitions in ---------------------------------------------------------------
    def add(self, publisher: str, sequence: int, obs, act, reward: float, next_obs,
            terminated: bool, truncated: bool = False, policy_version: int = 0,
            log_prob: float = float('nan'), hindsight=None) -> bool:
        """Store a transition; False (and counted in `rejected`) if its shape or values
        are unusable. hindsight: a transition's record for HER, as its relabeller's goals
        read it (navigation: episode id, pose, next pose, goal, observation layout, reward
        layout; core/her.py)."""
        self.sequences.see(publisher, sequence)
        arrays = usable(self.obs_dim, self.act_dim, obs, act, reward, next_obs,
                        log_prob if self.on_policy else 0.0)
        if arrays is None:
            self.rejected += 1
            return False
        self.env_steps += 1
        self.store(*arrays, float(reward), bool(terminated), bool(truncated),
                   int(policy_version), float(log_prob), publisher, sequence)
        if hindsight is not None:
            self.hindsight(publisher, arrays, float(reward), bool(terminated),
                           bool(truncated), *hindsight)
        return True

    def hindsight(self, publisher, arrays, reward, terminated, truncated, *record):
        """HER's relabelled copies (off-policy learners with her)."""

    def take(self, transitions) -> int:
        """add() each of a batch of rl_nav_msgs/Transition-like records (topics or bags);
        returns how many were rejected."""
        rejected = 0
        for t in transitions:
            her = ((t.episode_id, t.pose, t.next_pose, t.goal,
                    getattr(t, 'observation_layout', ''), getattr(t, 'reward_layout', ''))
                   if self.cfg.her and hasattr(t, 'goal') else None)
            rejected += not self.add(stream_key(getattr(t, 'publisher_id', ''), t.robot_id),
                                     t.sequence, t.observation, t.action,
                                     t.reward, t.next_observation, t.terminated,
                                     t.truncated, t.policy_version, t.log_prob, her)
        return rejected

    def store(self, obs, act, next_obs, reward, terminated, truncated, version, log_prob,
              publisher, sequence):
        raise NotImplementedError

    # ---- updates ----------------------------------------------------------------------
    def updates_due(self) -> int:
        raise NotImplementedError

    def update(self, n: int) -> int:
        raise NotImplementedError

    # ---- weights out ------------------------------------------------------------------
    def network(self) -> str:
        return describe(self.algo.actor, self.obs_dim, self.cfg.hidden, self.activation)

    obs_rms = None                      # RunningMeanStd of the observations, if scaled

    def obs_statistics(self) -> dict:
        rms = self.obs_rms
        if rms is None:
            return {}
        return {'obs_mean': rms.mean.astype(np.float32), 'obs_var': rms.var.astype(np.float32),
                'obs_clip': rms.clip}

    def new_policy_version(self) -> PolicyBundle:
        """Bump the policy version and export the published actor as that version."""
        self.version += 1
        return export_actor(self.algo.actor, self.version, self.cfg.algorithm,
                            self.network(), self.obs_dim, self.act_dim,
                            gradient_steps=self.updates, env_steps=self.env_steps,
                            observation_layout=self.observation_layout,
                            **self.obs_statistics())

    # ---- checkpoints ------------------------------------------------------------------
    def state(self) -> dict:
        return {'format': CHECKPOINT_FORMAT, 'algorithm': self.cfg.algorithm,
                'obs_dim': self.obs_dim, 'act_dim': self.act_dim, 'network': self.network(),
                'algo': self.algo.state_dict(), 'env_steps': self.env_steps,
                'version': self.version, 'lost': self.sequences.lost,
                'sequences': dict(self.sequences.last),
                'observation_layout': self.observation_layout}

    def restore(self, state: dict):
        """Load a checkpoint's state; ValueError naming what differs from this learner."""
        for key, mine in (('algorithm', self.cfg.algorithm), ('obs_dim', self.obs_dim),
                          ('act_dim', self.act_dim), ('network', self.network())):
            if state.get(key) != mine:
                raise ValueError(f'checkpoint {key} is {state.get(key)!r}, this trainer '
                                 f'runs {mine!r}')
        self.algo.load_state_dict(state['algo'])
        self.env_steps = int(state['env_steps'])
        self.version = int(state['version'])
        self.sequences.lost = int(state.get('lost', 0))
        self.observation_layout = str(state.get('observation_layout', ''))
        # each publisher's last sequence number at the checkpoint: what the killed trainer
        # took after it, and what was sent while no trainer ran, count as one gap
        self.sequences.last = {str(k): int(v) for k, v in state.get('sequences', {}).items()}

    @staticmethod
    def policy_from_state(state: dict) -> PolicyBundle:
        """The actor stored in a checkpoint, as the bundle agents load (checkpoints written
        before the pruning release may name another published actor: an average)."""
        actor = state.get('published_actor') or state['algo']['actor']
        tensors = {k: v.numpy().astype(np.float32) for k, v in actor.items()}
        rms = state['algo'].get('obs_rms')
        return PolicyBundle(int(state['version']), state['algorithm'], state['network'],
                            int(state['obs_dim']), int(state['act_dim']), tensors,
                            obs_mean=None if not rms else np.asarray(rms['mean'], np.float32),
                            obs_var=None if not rms else np.asarray(rms['var'], np.float32),
                            gradient_steps=int(state['algo']['updates']),
                            env_steps=int(state['env_steps']),
                            observation_layout=str(state.get('observation_layout', '')))


class OffPolicyLearner(LearnerBase):
    def __init__(self, cfg: LearnerConfig, obs_dim: int, act_dim: int, goals=None):
        super().__init__(cfg, obs_dim, act_dim)
        self.buffer = ReplayBuffer(obs_dim, act_dim, cfg.buffer_size, seed=cfg.seed,
                                   gamma=cfg.gamma)
        self.nstep = {}                 # (buffer, publisher) -> NStep (n_step > 1)
        self.demos = None               # ReplayBuffer of demonstrations, once given some
        self._rate = (time.monotonic(), 0)
        self.refill = 0                 # transitions collected again after resumes
        self.her = HindsightRelabeller(HER_K, cfg.seed, goals=goals) if cfg.her else None
        self.obs_rms = RunningMeanStd(obs_dim) if cfg.normalize_observations else None

    def restore(self, state: dict):
        super().restore(state)
        # the replay buffer is not in the checkpoint: gather learning_starts transitions
        # again before updating (not hundreds of updates on the first few), and owe no
        # updates for them afterwards (nor for those of earlier resumes)
        again = min(self.cfg.learning_starts, self.cfg.buffer_size)
        self.refill = int(state.get('refill', 0)) + again
        self._refill_until = self.env_steps + again
        if self.obs_rms is not None and state['algo'].get('obs_rms'):
            self.obs_rms.load(state['algo']['obs_rms'])

    def state(self) -> dict:
        state = {**super().state(), 'refill': self.refill}
        if self.obs_rms is not None:    # where policy_from_state reads it
            state['algo'] = {**state['algo'], 'obs_rms': self.obs_rms.state()}
        return state

    def hindsight(self, publisher, arrays, reward, terminated, truncated, *record):
        if self.her is None:
            return
        for o, a, r, nxt, term in self.her.take(publisher, arrays, reward, terminated,
                                                terminated or truncated, record):
            self.buffer.add(o, a, r, nxt, term)

    def store(self, obs, act, next_obs, reward, terminated, truncated, version, log_prob,
              publisher, sequence, buffer=None):
        buffer = self.buffer if buffer is None else buffer
        if self.obs_rms is not None:
            self.obs_rms.update(obs)
        if self.cfg.n_step <= 1:
            buffer.add(obs, act, reward, next_obs, terminated)
            return
        chain = self.nstep.setdefault((id(buffer), publisher),
                                      NStep(self.cfg.n_step, self.cfg.gamma))
        for o, a, ret, nxt, term, discount in chain.add(
                sequence, obs, act, reward, next_obs, terminated, truncated):
            buffer.add(o, a, ret, nxt, term, discount)

    def demonstrate(self, transitions, into_replay: bool = False) -> tuple[int, int]:
        """Store recorded transitions (rl_nav_msgs/Transition-like) as demonstrations, with
        the same validation and n-step chaining as live ones; they count neither as
        environment steps nor in the publishers' sequences. into_replay: into the replay
        buffer itself instead (a plain warm start). Returns (stored, rejected)."""
        if into_replay:
            buffer = self.buffer
        else:
            if self.demos is None:
                self.demos = ReplayBuffer(self.obs_dim, self.act_dim, self.cfg.buffer_size,
                                          seed=self.cfg.seed + 1, gamma=self.cfg.gamma)
            buffer = self.demos
        stored = rejected = 0
        for t in transitions:
            arrays = usable(self.obs_dim, self.act_dim, t.observation, t.action, t.reward,
                            t.next_observation)
            if arrays is None:
                rejected += 1
                continue
            self.store(*arrays, float(t.reward), bool(t.terminated), bool(t.truncated), 0,
                       0.0, 'demo/' + t.robot_id, int(t.sequence), buffer)
            stored += 1
        for key in [k for k in self.nstep if k[0] == id(buffer) and k[1].startswith('demo/')]:
            for o, a, ret, nxt, term, discount in self.nstep.pop(key).flush():
                buffer.add(o, a, ret, nxt, term, discount)
        return stored, rejected

    def minibatch(self) -> dict:
        """A minibatch of the replay buffer, demo_fraction of it (rounded) demonstrations
        when there are any."""
        size = self.cfg.batch_size
        k = 0
        if self.demos is not None and len(self.demos):
            k = int(round(size * self.cfg.demo_fraction))
        if k == 0:
            return self.scaled(self.buffer.sample(size))
        online, demos = self.buffer.sample(size - k), self.demos.sample(k)
        return self.scaled({key: torch.cat([online[key], demos[key]]) for key in online})

    def scaled(self, batch: dict) -> dict:
        """The batch's observations ('obs', and 'next_obs' where it has them) by the running
        statistics (normalize_observations)."""
        rms = self.obs_rms
        if rms is None:
            return batch
        mean = torch.as_tensor(rms.mean, dtype=torch.float32)
        std = torch.as_tensor(np.sqrt(rms.var + 1e-8), dtype=torch.float32)
        for key in ('obs', 'next_obs'):
            if key in batch:
                batch[key] = ((batch[key] - mean) / std).clamp(-rms.clip, rms.clip)
        return batch

    def updates_due(self) -> int:
        if self.env_steps < self.cfg.learning_starts or len(self.buffer) == 0:
            return 0
        if self.refill and self.env_steps < self._refill_until:
            return 0
        target = int((self.env_steps - self.cfg.learning_starts - self.refill + 1)
                     * self.cfg.updates_per_step)
        return max(target - self.updates, 0)

    def update(self, n: int) -> int:
        for _ in range(n):
            self.update_on(self.minibatch())
        return n

    def update_on(self, batch: dict):
        self.last_stats = self.algo.update(batch)
        now = time.monotonic()
        t0, u0 = self._rate
        if now - t0 >= 2.0:
            self.updates_per_second = (self.updates - u0) / (now - t0)
            self._rate = (now, self.updates)


class OnPolicyLearner(LearnerBase):
    on_policy = True
    activation = 'tanh'

    def __init__(self, cfg: LearnerConfig, obs_dim: int, act_dim: int):
        super().__init__(cfg, obs_dim, act_dim)
        self.buffer = RolloutBuffer(cfg.n_steps)

    def store(self, obs, act, next_obs, reward, terminated, truncated, version, log_prob,
              publisher, sequence):
        if hasattr(self.algo, 'observe'):   # an off-policy critic (Q-Prop) takes them all
            self.algo.observe(obs, act, reward, next_obs, terminated)
        if version != self.version:     # another policy's data: not usable here
            self.dropped += 1
            return
        self.buffer.add(publisher, obs, act, log_prob, reward, next_obs, terminated,
                        truncated)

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

    def new_policy_version(self) -> PolicyBundle:
        self.buffer.clear()             # data of older versions is now stale
        return super().new_policy_version()

    @property
    def obs_rms(self):
        return self.algo.obs_rms        # the algorithm scales its own rollouts


def make_learner(cfg: LearnerConfig, obs_dim: int, act_dim: int,
                 goals=None) -> LearnerBase:
    """goals: what HER's hindsight records mean (core/her.py; navigation's by default)."""
    if cfg.algorithm in ON_POLICY:
        return OnPolicyLearner(cfg, obs_dim, act_dim)
    return OffPolicyLearner(cfg, obs_dim, act_dim, goals)
