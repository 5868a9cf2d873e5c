"""PPO / A2C / REINFORCE: GAE by hand, the clipped surrogate, normalisation, learning."""

import numpy as np
import pytest
import torch

from rl_nav_agent.training.learner import LearnerConfig, make_learner
from rl_nav_agent.algorithms.normalizer import RunningMeanStd
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.algorithms.policy_gradient import PGConfig
from rl_nav_agent.algorithms.ppo import PPO, clipped_surrogate
from rl_nav_agent.algorithms.rollout_buffer import RolloutBuffer, gae

from test_sac_and_weights import PointGoal, run_episode


def test_gae_on_a_hand_computed_example():
    r, v, v_next = [1.0, 1.0, 1.0], [0.5, 0.5, 0.5], [0.5, 0.5, 0.7]
    # truncated at the end: bootstraps from V(s_3) = 0.7
    adv, ret = gae(r, v, v_next, [0, 0, 0], [0, 0, 1], gamma=0.9, lam=0.8)
    np.testing.assert_allclose(adv, [2.219792, 1.7636, 1.13], atol=1e-9)
    np.testing.assert_allclose(ret, adv + 0.5)
    # terminated at the end: no bootstrap
    adv, _ = gae(r, v, v_next, [0, 0, 1], [0, 0, 0], gamma=0.9, lam=0.8)
    np.testing.assert_allclose(adv, [1.8932, 1.31, 0.5], atol=1e-9)
    # an episode ends in the middle: the recursion stops there
    adv, _ = gae(r, v, v_next, [0, 1, 0], [0, 0, 1], gamma=0.9, lam=0.8)
    np.testing.assert_allclose(adv, [1.31, 0.5, 1.13], atol=1e-9)


def test_rollout_cut_is_bootstrapped_like_a_truncation():
    buf = RolloutBuffer(3)
    for t in range(3):
        buf.add('r0', np.zeros(2), np.zeros(2), -1.0, 1.0, np.zeros(2), False, False)
    assert buf.full()
    (_, seg), = list(buf.segments())
    assert list(seg['truncated']) == [False, False, True]


def test_clipped_surrogate_stops_the_gradient_outside_the_clip_range():
    ratio = torch.tensor([1.5, 1.5, 0.5, 0.5, 1.1, 0.9], requires_grad=True)
    adv = torch.tensor([1.0, -1.0, 1.0, -1.0, 2.0, -3.0])
    clipped_surrogate(ratio, adv, 0.2).sum().backward()
    # above 1 + eps with A > 0, below 1 - eps with A < 0: clipped, no gradient;
    # the pessimistic (unclipped) side keeps its gradient A; inside the range: A
    np.testing.assert_allclose(ratio.grad, [0.0, -1.0, 1.0, 0.0, 2.0, -3.0])


def test_ppo_normalises_advantages_per_minibatch():
    ppo = PPO(2, 1, PGConfig(hidden=(8,), normalize_obs=False))
    obs, act = torch.zeros(4, 2), torch.zeros(4, 1)
    with torch.no_grad():
        logp = ppo.actor.distribution(obs).log_prob(act).sum(-1)
    base = {'obs': obs, 'act': act, 'log_prob': logp, 'ret': torch.zeros(4),
            'value': torch.zeros(4)}
    a, _ = ppo.loss(dict(base, adv=torch.tensor([1.0, 2.0, 3.0, 4.0])))
    b, _ = ppo.loss(dict(base, adv=torch.tensor([10.0, 20.0, 30.0, 40.0]) + 7.0))
    assert a.item() == pytest.approx(b.item(), abs=1e-6)   # scale and shift removed


def test_running_mean_std_matches_numpy():
    rng = np.random.default_rng(0)
    data = rng.normal(3.0, 2.0, size=(1000, 4))
    rms = RunningMeanStd(4)
    for chunk in np.array_split(data, 7):
        rms.update(chunk)
    np.testing.assert_allclose(rms.mean, data.mean(0), atol=1e-3)
    np.testing.assert_allclose(rms.var, data.var(0), rtol=1e-3)


@pytest.mark.parametrize('algorithm,steps,threshold', [('ppo', 30_000, -6.5),
                                                       ('a2c', 30_000, -12.0),
                                                       ('reinforce', 30_000, -12.0)])
def test_on_policy_learning_through_the_version_protocol(algorithm, steps, threshold):
    """Data of the current version only; a new version after every update."""
    torch.manual_seed(0)
    env = PointGoal(seed=0)
    learner = make_learner(LearnerConfig(algorithm=algorithm, hidden=(32, 32), n_steps=1024,
                                         epochs=10, minibatch_size=64, learning_rate=3e-3,
                                         seed=0),
                           obs_dim=2, act_dim=2)
    policy = Policy(2, 2, seed=0)
    policy.load(learner.new_policy_version())                 # version 1, as the trainer publishes
    obs, seq = env.reset(), 0
    for _ in range(steps):
        a, logp, raw = policy.act(obs)
        nxt, r, term, trunc = env.step(a)
        learner.add('p', seq, obs, raw, r, nxt, term, trunc, policy.version, logp)
        seq += 1
        obs = env.reset() if (term or trunc) else nxt
        if learner.updates_due():
            learner.update(1)
            policy.load(learner.new_policy_version())
    # a stale transition is dropped, not learned from
    assert learner.add('p', seq, obs, raw, 0.0, obs, False, False, 0, -1.0)
    assert learner.dropped >= 1
    eval_env = PointGoal(seed=123)
    learned = np.mean([run_episode(eval_env, lambda o: policy.act(o, deterministic=True)[0])
                       for _ in range(20)])
    assert learned > threshold, (algorithm, learned)
