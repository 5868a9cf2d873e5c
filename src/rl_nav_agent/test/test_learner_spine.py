"""One learner spine: what the trainer asks a learner, DDPG as TD3's configuration, seeding
without torch's global state, CleanRL's PPO details, finite-only bag replay."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from rl_nav_agent.algorithms.ddpg import DDPG, DDPGConfig
from rl_nav_agent.algorithms.policy_gradient import PGConfig
from rl_nav_agent.algorithms.ppo import PPO
from rl_nav_agent.algorithms.replay_buffer import ReplayBuffer
from rl_nav_agent.algorithms.sac import SAC, SACConfig
from rl_nav_agent.algorithms.td3 import TD3, TD3Config
from rl_nav_agent.bags.replay import fill_replay_buffer
from rl_nav_agent.training.learner import (LearnerConfig, OffPolicyLearner, OnPolicyLearner,
                                           make_learner)

from test_bags import STORE, T, transition
from rl_nav_agent.bags.writer import SplitBagWriter


def record(seq, obs_dim=3, reward=0.5, version=0, log_prob=-1.0):
    return SimpleNamespace(robot_id='r', sequence=seq, observation=np.zeros(obs_dim),
                           action=np.zeros(2), reward=reward,
                           next_observation=np.zeros(obs_dim), terminated=False,
                           truncated=False, policy_version=version, log_prob=log_prob)


def test_the_trainer_asks_the_learner_what_it_is():
    off = make_learner(LearnerConfig(algorithm='sac', hidden=(8,)), 3, 2)
    on = make_learner(LearnerConfig(algorithm='ppo', hidden=(8,)), 3, 2)
    assert isinstance(off, OffPolicyLearner) and not off.on_policy
    assert isinstance(on, OnPolicyLearner) and on.on_policy
    for learner in (off, on):
        rejected = learner.take([record(0), record(1, obs_dim=4), record(2, reward=math.nan),
                                 record(3, log_prob=math.nan)])
        # NaN log-probs matter only on-policy (TD3 and DDPG send none)
        assert rejected == (3 if learner.on_policy else 2)
        assert learner.rejected == rejected and learner.sequences.lost == 0
    assert len(off.buffer) == 2 and on.buffer.count == 1
    before = off.version
    bundle = off.new_policy_version()
    assert off.version == bundle.version == before + 1


def test_a_checkpoint_of_another_configuration_is_refused_with_both_named():
    sac = make_learner(LearnerConfig(algorithm='sac', hidden=(8,)), 3, 2)
    td3 = make_learner(LearnerConfig(algorithm='td3', hidden=(8,)), 3, 2)
    with pytest.raises(ValueError, match="algorithm is 'sac'.*runs 'td3'"):
        td3.restore(sac.state())
    wide = make_learner(LearnerConfig(algorithm='sac', hidden=(16,)), 3, 2)
    with pytest.raises(ValueError, match='network'):
        wide.restore(sac.state())


def test_a_resumed_learner_counts_what_it_missed_since_its_checkpoint():
    """Each publisher's last sequence number is checkpointed: transitions the killed
    trainer took after its checkpoint, and those sent while none ran, are one gap."""
    for algorithm in ('sac', 'ppo'):
        cfg = LearnerConfig(algorithm=algorithm, hidden=(8,))
        learner = make_learner(cfg, 3, 2)
        learner.take([record(seq) for seq in range(10)])
        state = learner.state()
        resumed = make_learner(cfg, 3, 2)
        resumed.restore(state)
        resumed.take([record(15), record(16)])
        assert resumed.sequences.lost == 5, algorithm            # 10 .. 14
        resumed.take([record(0)])                 # a restarted agent: not a loss
        assert resumed.sequences.lost == 5 and resumed.sequences.restarts == 1


def test_a_resumed_learner_refills_its_buffer_before_updating_and_owes_nothing():
    """The replay buffer is not checkpointed: after a resume, learning_starts transitions
    are gathered again before any update, and no burst of updates follows for them, however
    many times the trainer was restarted."""
    cfg = LearnerConfig(algorithm='sac', hidden=(8,), learning_starts=50, batch_size=8,
                        n_step=1)
    state = None
    for restart in range(3):
        learner = make_learner(cfg, 3, 2)
        if state is not None:
            learner.restore(state)
            assert len(learner.buffer) == 0
            for seq in range(49):
                learner.take([record(seq)])
                assert learner.updates_due() == 0
        seqs = range(1000 * restart, 1000 * restart + 60)
        for seq in seqs:
            learner.take([record(seq)])
            learner.update(learner.updates_due())
        # one update per transition from the learning_starts-th (first or renewed) on:
        # 11 of the first 60, then 59 more per restart (the 50th refill is the 1st of 60)
        assert learner.updates == 11 + 59 * restart, restart
        state = learner.state()
    assert state['refill'] == 2 * 50


def test_ddpg_is_td3_with_one_critic_no_smoothing_and_no_delay():
    ddpg = DDPG(3, 1, DDPGConfig(hidden=(8,)))
    assert isinstance(ddpg, TD3) and ddpg.algorithm == 'ddpg'
    assert ddpg.q.n == 1 and ddpg.cfg.policy_noise == 0 and ddpg.cfg.policy_delay == 1
    batch = {'obs': torch.randn(8, 3), 'act': torch.rand(8, 1), 'next_obs': torch.randn(8, 3),
             'rew': torch.randn(8), 'terminated': torch.zeros(8)}
    assert torch.equal(ddpg.critic_target(batch), ddpg.critic_target(batch))   # no noise
    before = [p.clone() for p in ddpg.actor.parameters()]
    ddpg.update(batch)                                  # the actor moves at every update
    assert not all(torch.equal(a, b) for a, b in zip(before, ddpg.actor.parameters()))


@pytest.mark.parametrize('algorithm', ['sac', 'td3', 'ddpg', 'ppo', 'a2c', 'trpo', 'qprop'])
def test_the_learning_rate_reaches_every_optimizer_of_every_algorithm(algorithm):
    # DDPG once kept the paper's rates (actor 1e-4, critic 1e-3) whatever learning_rate said:
    # a search over it changed nothing
    learner = make_learner(LearnerConfig(algorithm=algorithm, learning_rate=7e-4,
                                         hidden=(8,)), 3, 2)
    optimizers = [v for v in vars(learner.algo).values()
                  if isinstance(v, torch.optim.Optimizer)]
    assert optimizers, f'{algorithm}: no optimizer found'
    if algorithm == 'qprop':    # its off-policy Q critic keeps a rate of its own
        assert learner.algo.q_opt.param_groups[0]['lr'] == PGConfig().q_lr
        optimizers.remove(learner.algo.q_opt)
    for optimizer in optimizers:
        for group in optimizer.param_groups:
            assert group['lr'] == pytest.approx(7e-4), (algorithm, optimizer)


@pytest.mark.parametrize('make', [
    lambda s: SAC(4, 2, SACConfig(hidden=(8,)), seed=s),
    lambda s: TD3(4, 2, TD3Config(hidden=(8,)), seed=s),
    lambda s: DDPG(4, 2, DDPGConfig(hidden=(8,)), seed=s),
    lambda s: PPO(4, 2, PGConfig(hidden=(8,)), seed=s)])
def test_algorithms_seed_their_own_generators_not_torchs(make):
    torch.manual_seed(123)
    expected = torch.rand(4)
    torch.manual_seed(123)
    a = make(0)
    assert torch.equal(torch.rand(4), expected), 'the constructor touched the global RNG'
    torch.manual_seed(999)                              # any global state: same networks
    b = make(0)
    for pa, pb in zip(a.actor.parameters(), b.actor.parameters()):
        assert torch.equal(pa, pb)
    c = make(1)
    assert not all(torch.equal(pa, pc) for pa, pc in zip(a.actor.parameters(),
                                                         c.actor.parameters()))
    if not isinstance(a, PPO):                          # the updates' noise is theirs too
        batch = {'obs': torch.randn(8, 4), 'act': torch.rand(8, 2) * 2 - 1,
                 'next_obs': torch.randn(8, 4), 'rew': torch.randn(8),
                 'terminated': torch.zeros(8)}
        torch.manual_seed(1)
        sa = a.update(batch)
        torch.manual_seed(2)
        sb = b.update(batch)
        assert sa == sb


def ppo_segments(n=64, seed=0):
    rng = np.random.default_rng(seed)
    seg = {'obs': rng.normal(size=(n, 3)).astype(np.float32),
           'act': rng.normal(size=(n, 2)).astype(np.float32),
           'log_prob': np.full(n, -2.0, np.float32), 'rew': rng.normal(size=n),
           'next_obs': rng.normal(size=(n, 3)).astype(np.float32),
           'terminated': np.zeros(n, bool), 'truncated': np.r_[np.zeros(n - 1, bool), True]}
    return [('r', seg)]


def test_ppo_orthogonal_init_heads_as_in_cleanrl():
    ppo = PPO(3, 2, PGConfig(hidden=(16, 16)))
    first, square = ppo.actor.net[0].weight, ppo.actor.net[2].weight   # (16, 3), (16, 16)
    torch.testing.assert_close(first.T @ first, 2.0 * torch.eye(3), atol=1e-4, rtol=0)
    torch.testing.assert_close(square @ square.T, 2.0 * torch.eye(16), atol=1e-4, rtol=0)
    head = ppo.actor.net[-1].weight.detach()
    assert float(head.norm(dim=1).max()) == pytest.approx(0.01, rel=1e-3)
    assert float(ppo.critic.net[-1].weight.detach().norm()) == pytest.approx(1.0, rel=1e-3)
    assert all(float(m.bias.detach().abs().max()) == 0.0 for m in ppo.actor.net
               if isinstance(m, torch.nn.Linear))


def test_ppo_value_clipping_bounds_the_value_loss_gradient():
    loss = {}
    for clip in (True, False):
        ppo = PPO(3, 2, PGConfig(hidden=(8,), clip_vloss=clip))
        mb = ppo.prepare(ppo_segments())
        mb = {k: v for k, v in mb.items() if k != 'raw_obs'}
        mb['value'] = mb['value'] + 5.0        # old values far from the new ones
        loss[clip] = ppo.loss(mb)[1]['value_loss']
    assert loss[True] > loss[False]             # the clipped (pessimistic) branch is taken


def test_ppo_learning_rate_anneals_and_target_kl_stops_epochs():
    ppo = PPO(3, 2, PGConfig(hidden=(8,), lr=1e-3, total_iterations=4, epochs=2,
                             minibatch_size=32))
    rates = [ppo.update(ppo_segments(seed=k))['learning_rate'] for k in range(4)]
    np.testing.assert_allclose(rates, [1e-3, 7.5e-4, 5e-4, 2.5e-4])
    strict = PPO(3, 2, PGConfig(hidden=(8,), epochs=10, minibatch_size=16, lr=0.05,
                                target_kl=1e-6))
    stats = strict.update(ppo_segments())
    assert stats['stopped_early'] == 1.0 and strict.updates < 10 * 4
    free = PPO(3, 2, PGConfig(hidden=(8,), epochs=10, minibatch_size=16, lr=0.05))
    free.update(ppo_segments())
    assert free.updates == 10 * 4


def test_bag_replay_skips_non_finite_transitions(tmp_path):
    writer = SplitBagWriter(tmp_path / 'rec', STORE, 'mcap')
    writer.add_topic('/transitions', T)
    for i in range(6):
        t = transition(i)
        if i == 2:
            t.reward = float('nan')
        if i == 4:
            t.next_observation[3] = float('inf')
        writer.write('/transitions', (i + 1) * 100_000_000, bytes(STORE.serialize_cdr(t, T)))
    writer.close()
    buf = ReplayBuffer(25, 2, 100)
    assert fill_replay_buffer(buf, [tmp_path / 'rec']) == 4
    assert np.all(np.isfinite(buf.rew[:4])) and np.all(np.isfinite(buf.next_obs[:4]))
    np.testing.assert_array_equal(buf.obs[:4, 0], [0, 1, 3, 5])


def test_scaled_observations_train_on_running_statistics_and_travel_with_the_weights(
        tmp_path):
    """normalize_observations: raw observations in the buffer, minibatches scaled by the
    running mean and variance of those taken, the same statistics in the published actor
    (so an agent scales as the learner did) and in the checkpoint."""
    from rl_nav_agent.core.policy import Policy
    from rl_nav_agent.training.checkpoint import load_checkpoint, save_checkpoint
    cfg = LearnerConfig(normalize_observations=True, learning_starts=10, batch_size=64,
                        hidden=(16, 16), n_step=1)
    learner = make_learner(cfg, 3, 2)
    rng = np.random.default_rng(0)
    offset, scale = np.array([100.0, -5.0, 0.0]), np.array([10.0, 0.1, 1.0])
    for seq in range(400):
        obs = offset + scale * rng.standard_normal(3)
        learner.add('r', seq, obs, np.zeros(2), 0.0, obs, False)
    assert np.allclose(learner.buffer.obs[:400].mean(0), offset, atol=2.0)   # raw
    rms = learner.obs_rms
    assert np.allclose(rms.mean, offset, atol=2.0) and np.allclose(
        np.sqrt(rms.var), scale, rtol=0.15)
    batch = learner.minibatch()
    for key in ('obs', 'next_obs'):
        assert batch[key].mean(0).abs().max() < 0.5 and batch[key].std(0).sub(1).abs().max() < 0.3
    bundle = learner.new_policy_version()
    assert np.allclose(bundle.obs_mean, rms.mean) and np.allclose(bundle.obs_var, rms.var)
    policy = Policy(3, 2, backend='numpy')
    policy.load(bundle)
    raw = offset + scale * np.array([1.0, -1.0, 0.5])
    assert np.allclose(policy.normalise(raw), rms.normalise(raw), atol=1e-5)
    save_checkpoint(tmp_path / 'c.pt', learner.state())
    state = load_checkpoint(tmp_path / 'c.pt')
    resumed = make_learner(cfg, 3, 2)
    resumed.restore(state)
    assert np.allclose(resumed.obs_rms.mean, rms.mean) and resumed.obs_rms.count == rms.count
    assert np.allclose(OffPolicyLearner.policy_from_state(state).obs_mean, rms.mean)
    plain = make_learner(LearnerConfig(learning_starts=10, hidden=(16, 16)), 3, 2)
    assert plain.obs_rms is None and plain.new_policy_version().obs_mean is None
