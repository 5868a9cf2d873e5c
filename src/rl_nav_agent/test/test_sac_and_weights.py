"""SAC's classic bugs, a learning test, weights validation, checkpoints, the learner."""

import copy
import math
import pickle

import numpy as np
import pytest
import torch

from rl_nav_agent.training.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from rl_nav_agent.training.learner import LearnerConfig, OffPolicyLearner, SequenceTracker
from rl_nav_agent.algorithms.networks import (SquashedGaussianActor, TwinQ, build_actor,
                                              describe, tanh_log_det)
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer
from rl_nav_agent.algorithms.sac import SAC, SACConfig
from rl_nav_agent.core.weights import PolicyBundle, WeightsError, export_actor, import_actor


def test_tanh_log_prob_correction_matches_torch_transformed_distribution():
    torch.manual_seed(0)
    actor = SquashedGaussianActor(5, 3, (16,))
    obs = torch.randn(64, 5)
    mean, log_std = actor(obs)
    u = mean + log_std.exp() * torch.randn_like(mean)
    ours = (torch.distributions.Normal(mean, log_std.exp()).log_prob(u).sum(-1)
            - tanh_log_det(u))
    ref = torch.distributions.TransformedDistribution(
        torch.distributions.Normal(mean, log_std.exp()),
        [torch.distributions.transforms.TanhTransform()])
    np.testing.assert_allclose(ours.detach(), ref.log_prob(torch.tanh(u)).sum(-1).detach(),
                               rtol=1e-4, atol=1e-4)
    # summed over action dimensions: one value per sample
    a, logp = actor.sample(obs)
    assert logp.shape == (64,) and torch.all(a.abs() < 1)


def test_critic_target_masks_only_terminated_transitions():
    sac = SAC(3, 1, SACConfig(hidden=(8,), gamma=0.9))
    for p in sac.q_target.parameters():               # constant Q1' = 2 and Q2' = 3
        p.data.zero_()
    sac.q_target.biases[-1].data[0].fill_(2.0)
    sac.q_target.biases[-1].data[1].fill_(3.0)
    with torch.no_grad():
        sac.log_alpha.fill_(math.log(1e-9))           # alpha ~ 0: target = r + g * min Q'
    batch = {'obs': torch.zeros(3, 3), 'act': torch.zeros(3, 1), 'next_obs': torch.zeros(3, 3),
             'rew': torch.tensor([1.0, 1.0, 1.0]),
             'terminated': torch.tensor([0.0, 1.0, 0.0])}
    # row 0: ongoing, row 1: terminated (no bootstrap), row 2: truncated (bootstraps)
    target = sac.critic_target(batch)
    np.testing.assert_allclose(target, [1 + 0.9 * 2.0, 1.0, 1 + 0.9 * 2.0], atol=1e-5)


def test_twin_q_equals_two_separate_networks():
    torch.manual_seed(0)
    twin = TwinQ(4, 2, (8, 8))
    obs, act = torch.randn(5, 4), torch.randn(5, 2)
    for k in range(2):
        x = torch.cat([obs, act], -1)
        for i, (w, b) in enumerate(zip(twin.weights, twin.biases)):
            x = x @ w[k] + b[k]
            if i < 2:
                x = torch.relu(x)
        torch.testing.assert_close(twin(obs, act)[k], x.squeeze(-1))


def test_temperature_moves_toward_the_target_entropy():
    sac = SAC(2, 2, SACConfig(hidden=(16,), alpha_lr=0.05))
    buf = ReplayBuffer(2, 2, 100)
    rng = np.random.default_rng(0)
    for _ in range(100):
        buf.add(rng.normal(size=2), rng.uniform(-1, 1, 2), 0.0, rng.normal(size=2), False)
    assert sac.target_entropy == -2.0
    for _ in range(50):
        stats = sac.update(buf.sample(64))
    # the initial policy's entropy is far above -2: alpha must decrease from 1
    assert stats['alpha'] < 0.5


class PointGoal:
    """2D point, start at random, goal at the origin; action = velocity. Return ~ -sum dist."""

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)

    def reset(self):
        self.p = self.rng.uniform(-1, 1, 2).astype(np.float32)
        self.t = 0
        return self.p.copy()

    def step(self, a):
        self.p = np.clip(self.p + 0.1 * np.clip(a, -1, 1), -2, 2).astype(np.float32)
        self.t += 1
        d = float(np.linalg.norm(self.p))
        return self.p.copy(), -d, False, self.t >= 30


def run_episode(env, act):
    obs, total, done = env.reset(), 0.0, False
    while not done:
        obs, r, term, trunc = env.step(act(obs))
        total += r
        done = term or trunc
    return total


def train_point_goal(algorithm: str, noise: float = 0.0, steps: int = 4000,
                     **config) -> Policy:
    """Off-policy learning on PointGoal with fixed seeds; returns the final policy.
    noise: the agent's Gaussian exploration noise for deterministic actors; config: more
    LearnerConfig fields."""
    torch.manual_seed(0)
    env = PointGoal(seed=0)
    learner = OffPolicyLearner(LearnerConfig(algorithm=algorithm, hidden=(64, 64),
                                             batch_size=64, learning_starts=500,
                                             buffer_size=10_000, seed=0, **config),
                               obs_dim=2, act_dim=2)
    policy = Policy(2, 2, seed=0)
    rng = np.random.default_rng(0)
    obs, seq = env.reset(), 0
    for step in range(steps):
        a, _, _ = policy.act(obs)
        if noise and policy.actor is not None:
            a = np.clip(a + rng.normal(0, noise, 2), -1, 1).astype(np.float32)
        nxt, r, term, trunc = env.step(a)
        learner.add('p', seq, obs, a, r, nxt, term)
        seq += 1
        obs = env.reset() if (term or trunc) else nxt
        learner.update(learner.updates_due())
        if step % 500 == 499:
            policy.load(learner.new_policy_version())
    return policy


def learned_return(policy: Policy) -> float:
    eval_env = PointGoal(seed=123)
    return float(np.mean([run_episode(eval_env,
                                      lambda o: policy.act(o, deterministic=True)[0])
                          for _ in range(20)]))


def test_sac_learns_to_reach_a_goal():
    """Fixed seeds and a 4,000-step budget: the learned return beats random by far."""
    learned = learned_return(train_point_goal('sac'))
    rng = np.random.default_rng(1)
    eval_env = PointGoal(seed=123)
    random = np.mean([run_episode(eval_env, lambda o: rng.uniform(-1, 1, 2))
                      for _ in range(20)])
    # moving straight to the origin from |p| ~ 0.77 costs about -4.5; random is about -25
    assert learned > -6.0, (learned, random)
    assert random < -15.0


def test_weights_round_trip_and_validation():
    actor = SquashedGaussianActor(25, 2, (32, 32))
    net = describe(actor, 25, (32, 32), 'relu')
    bundle = export_actor(actor, 3, 'sac', net, 25, 2)
    back = import_actor(bundle, 25, 2)
    x = torch.randn(4, 25)
    torch.testing.assert_close(back.deterministic(x), actor.deterministic(x))

    wrong_shape = copy.deepcopy(bundle)
    wrong_shape.tensors['net.0.weight'] = np.zeros((32, 24), np.float32)
    with pytest.raises(WeightsError, match=r"'net.0.weight' has shape \(32, 24\)"):
        import_actor(wrong_shape, 25, 2)
    nan = copy.deepcopy(bundle)
    nan.tensors['net.2.bias'][0] = np.nan
    with pytest.raises(WeightsError, match='non-finite'):
        import_actor(nan, 25, 2)
    missing = copy.deepcopy(bundle)
    del missing.tensors['net.4.bias']
    with pytest.raises(WeightsError, match='missing'):
        import_actor(missing, 25, 2)
    with pytest.raises(WeightsError, match='observation values'):
        import_actor(bundle, 30, 2)
    bad_net = copy.deepcopy(bundle)
    bad_net.network = '{"kind": "transformer"}'
    with pytest.raises(WeightsError):
        import_actor(bad_net, 25, 2)


def test_policy_keeps_its_weights_when_new_ones_are_bad():
    actor = SquashedGaussianActor(4, 2, (8,))
    bundle = export_actor(actor, 1, 'sac', describe(actor, 4, (8,), 'relu'), 4, 2)
    policy = Policy(4, 2)
    assert policy.version == 0
    policy.load(bundle)
    bad = copy.deepcopy(bundle)
    bad.version = 2
    bad.tensors['net.0.weight'] = np.zeros((3, 3), np.float32)
    with pytest.raises(WeightsError):
        policy.load(bad)
    assert policy.version == 1
    a, logp, _ = policy.act(np.zeros(4, np.float32))
    assert a.shape == (2,) and np.isfinite(logp)


def test_build_actor_rejects_garbage():
    with pytest.raises(ValueError, match='not valid'):
        build_actor('not json')


@pytest.mark.filterwarnings('ignore:Detected pickle protocol')
def test_checkpoints_are_atomic_and_never_unpickle(tmp_path):
    path = tmp_path / 'ck' / 'latest.pt'
    save_checkpoint(path, {'format': 1, 'x': torch.ones(3), 'n': 5})
    assert load_checkpoint(path)['n'] == 5
    assert [p.name for p in path.parent.iterdir()] == ['latest.pt']   # no temp files left
    path.write_bytes(path.read_bytes()[:40])                          # truncated
    with pytest.raises(CheckpointError):
        load_checkpoint(path)

    class Evil:
        def __reduce__(self):
            return (exec, ("raise SystemExit('pwned')",))
    evil = tmp_path / 'evil.pt'
    torch.save({'format': 1, 'payload': Evil()}, evil)
    with pytest.raises(CheckpointError):
        load_checkpoint(evil)
    plain = tmp_path / 'plain.pt'
    plain.write_bytes(pickle.dumps({'format': 1}))
    with pytest.raises(CheckpointError):
        load_checkpoint(plain)


def test_learner_counts_gaps_keeps_the_ratio_and_resumes(tmp_path):
    tracker = SequenceTracker()
    for s in (0, 1, 2, 5, 6, 10):
        tracker.see('a', s)
    tracker.see('b', 0)
    assert tracker.lost == 2 + 3
    cfg = LearnerConfig(hidden=(16,), batch_size=8, learning_starts=10, updates_per_step=2.0)
    learner = OffPolicyLearner(cfg, 3, 2)
    rng = np.random.default_rng(0)
    for i in range(20):
        assert learner.add('a', i, rng.normal(size=3), rng.uniform(-1, 1, 2), 0.1,
                           rng.normal(size=3), False)
    assert not learner.add('a', 20, np.zeros(4), np.zeros(2), 0.0, np.zeros(4), False)
    assert not learner.add('a', 21, np.zeros(3), np.zeros(2), math.nan, np.zeros(3), False)
    assert learner.rejected == 2
    assert learner.updates_due() == (20 - 10 + 1) * 2
    learner.update(learner.updates_due())
    assert learner.updates_due() == 0
    bundle = learner.new_policy_version()
    save_checkpoint(tmp_path / 'latest.pt', learner.state())
    again = OffPolicyLearner(cfg, 3, 2)
    again.restore(load_checkpoint(tmp_path / 'latest.pt'))
    assert (again.updates, again.env_steps, again.version) == (22, 20, 1)
    torch.testing.assert_close(again.algo.actor.state_dict(), learner.algo.actor.state_dict())
    assert isinstance(bundle, PolicyBundle) and bundle.gradient_steps == 22
    with pytest.raises(ValueError, match='obs_dim'):
        OffPolicyLearner(cfg, 4, 2).restore(learner.state())


def test_weights_of_an_unknown_algorithm_are_refused_and_the_lists_agree():
    from rl_nav_agent.core.weights import ALGORITHMS, WeightsError, import_actor
    from rl_nav_agent.training.learner import ALGORITHMS as LEARNERS
    from rl_nav_agent.training.learner import LearnerConfig, make_learner
    assert set(ALGORITHMS) == set(LEARNERS)
    bundle = make_learner(LearnerConfig(hidden=(8, 8)), 5, 2).new_policy_version()
    import_actor(bundle)                                          # as published: fine
    bundle.algorithm = 'alphago'
    with pytest.raises(WeightsError, match="unknown algorithm 'alphago'"):
        import_actor(bundle)
