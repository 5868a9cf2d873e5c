"""The trainer's intake core (training/intake.py), without ROS: admission (sizes, layouts,
validation, the first usable transition), lag back-pressure, versions and checkpoints."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from rl_nav_agent.core import outcomes
from rl_nav_agent.training.intake import (Intake, IntakeConfig, ResumeError, intake_config,
                                          stats_row, summary, transitions_dropped)
from rl_nav_agent.training.learner import LearnerConfig
from rl_nav_common.complaints import Complaints

LAYOUT = 's4r3.5g10f4.7124t0'


class Log:
    def __init__(self):
        self.lines = []

    def info(self, text):
        self.lines.append(('info', text))

    def warning(self, text):
        self.lines.append(('warning', text))

    def error(self, text):
        self.lines.append(('error', text))

    def text(self) -> str:
        return '\n'.join(t for _, t in self.lines)


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def transition(seq, obs_dim=4, layout=LAYOUT, reward=0.0, publisher='host/agent'):
    return SimpleNamespace(
        robot_id='robot_0', publisher_id=publisher, sequence=seq, episode_id=1,
        observation=np.full(obs_dim, 0.1, np.float32), action=np.zeros(2, np.float32),
        reward=reward, next_observation=np.full(obs_dim, 0.2, np.float32), terminated=False,
        truncated=False, policy_version=0, log_prob=0.0, observation_layout=layout)


def intake(tmp_path, algorithm='sac', clock=None, her=False, **cfg):
    log, published = Log(), []
    learner = LearnerConfig(algorithm=algorithm, hidden=(8,), batch_size=4, learning_starts=4,
                            n_step=1, n_steps=8, minibatch_size=4, epochs=1, her=her)
    settings = IntakeConfig(run_dir=str(tmp_path / 'run'), **cfg)
    core = Intake(learner, settings, log, Complaints(log, period=0.0), published.append,
                  clock=clock or Clock())
    return core, log, published


def test_the_first_usable_transition_makes_the_learner_and_states_the_layout(tmp_path):
    core, log, _ = intake(tmp_path)
    assert core.start() == 'a new run' and core.learner is None
    core.take([transition(0, reward=math.nan), transition(1, obs_dim=0)])
    assert core.learner is None and core.dropped == 2
    assert 'before the first usable one' in log.text()
    core.take([transition(2)])
    assert core.learner.obs_dim == 4 and core.learner.observation_layout == LAYOUT
    assert f"observation layout '{LAYOUT}'" in log.text()


def test_transitions_of_another_layout_are_dropped_and_named(tmp_path):
    core, log, _ = intake(tmp_path)
    core.start()
    core.take([transition(0)])
    core.take([transition(1, layout='s5r3.5g10f4.7124t0', publisher='other/agent'),
               transition(2), transition(3, layout='')])   # '' : never stated, kept
    assert core.layout_dropped == 1 and core.learner.env_steps == 3
    assert "from 'other/agent' of observation layout 's5r3.5g10f4.7124t0'" in log.text()


def test_invalid_transitions_are_rejected_by_the_learner_with_the_reason(tmp_path):
    core, log, _ = intake(tmp_path)
    core.start()
    core.take([transition(0)])
    core.take([transition(1, reward=math.inf), transition(2)])
    assert core.learner.rejected == 1 and core.learner.env_steps == 2
    assert 'dropped 1 of 2 transition(s)' in log.text() and 'reward' in log.text()
    assert transitions_dropped(core) == 1


def test_oversized_batches_are_dropped_whole(tmp_path):
    core, log, _ = intake(tmp_path, max_batch_transitions=3, max_batch_bytes=2000)
    core.start()
    assert core.refuse_size(2001) and not core.refuse_size(2000)
    assert core.dropped_batches == 1 and 'more than max_batch_bytes 2000' in log.text()
    core.take_batch([transition(i) for i in range(4)])
    assert core.learner is None and core.dropped == 4
    assert 'more than max_batch_transitions 3' in log.text()
    core.take_batch([transition(i) for i in range(3)])
    assert core.learner.env_steps == 3


def test_a_trainer_behind_its_intake_pauses_updates_until_it_caught_up(tmp_path):
    core, log, _ = intake(tmp_path, max_intake_lag=2.0)
    core.start()
    core.take([transition(i) for i in range(10)])
    core.note_lag(published_ns=1_000_000_000, now_ns=4_000_000_000)     # 3 s behind
    core.tick()
    assert core.learner.updates == 0 and core.catch_up_ticks == 1
    assert 'updates paused' in log.text()
    core.note_lag(published_ns=3_500_000_000, now_ns=4_000_000_000)     # 0.5 s
    core.tick()
    assert core.learner.updates == 4                  # max_updates_per_tick
    core.note_lag(published_ns=1_000_000_000, now_ns=9_000_000_000)
    core.tick()                                       # taken then: behind
    assert core.learner.updates == 4
    core.tick()                                       # nothing taken since: no lag
    assert core.learner.updates == 7                  # 10 - 4 + 1 due in all


def test_with_max_intake_lag_zero_it_never_pauses(tmp_path):
    core, _, _ = intake(tmp_path, max_intake_lag=0.0)
    core.start()
    core.take([transition(i) for i in range(10)])
    core.note_lag(published_ns=1, now_ns=10**12)
    core.tick()
    assert core.learner.updates == 4 and core.catch_up_ticks == 0


def test_versions_are_published_every_publish_every_updates(tmp_path):
    core, _, published = intake(tmp_path, publish_every=3, max_updates_per_tick=2)
    core.start()
    core.take([transition(i) for i in range(20)])
    for _ in range(4):
        core.tick()
    assert core.learner.updates == 8
    assert [b.version for b in published] == [1, 2]       # after 4 and 8 updates (2 a tick)
    assert published[-1].gradient_steps == 8 and published[-1].observation_layout == LAYOUT


def test_an_on_policy_learner_publishes_version_1_at_once_and_after_each_update(tmp_path):
    core, _, published = intake(tmp_path, algorithm='ppo')
    core.start()
    core.take([transition(0)])
    assert [b.version for b in published] == [1]
    core.take([SimpleNamespace(**{**vars(transition(i)), 'policy_version': 1})
               for i in range(1, 9)])
    core.tick()
    assert [b.version for b in published] == [1, 2] and core.learner.updates > 0
    core.tick()                                       # no new rollout: no new version
    assert len(published) == 2


def test_checkpoints_by_updates_and_by_time_and_resumed_versions_skip_ahead(tmp_path):
    clock = Clock()
    core, _, _ = intake(tmp_path, clock=clock, checkpoint_every=6, checkpoint_period=30.0,
                        max_updates_per_tick=2, publish_every=2)
    core.start()
    core.take([transition(i) for i in range(20)])
    core.tick()
    assert not core.checkpoint_path.exists()
    clock.now = 31.0                                   # by time, with an update since
    core.tick()
    assert core.checkpoint_path.exists() and core.last_checkpoint == 4
    core.tick()
    core.tick()                                        # 8 updates: 6 since... by updates
    assert core.last_checkpoint == 4
    core.tick()
    assert core.last_checkpoint == 10
    version = core.learner.version
    again, log, published = intake(tmp_path, checkpoint_every=6, max_updates_per_tick=2)
    assert again.start().startswith('resumed at 10 updates and 20 transitions')
    # numbered above anything the killed trainer may have published after its checkpoint
    assert published[0].version == core.learner.version + 6 + 2 + 1 >= version + 9


def test_a_checkpoint_of_another_configuration_refuses_to_start(tmp_path):
    core, _, _ = intake(tmp_path)
    core.start()
    core.take([transition(i) for i in range(6)])
    core.tick()
    core.save()
    other, _, _ = intake(tmp_path, algorithm='td3')
    with pytest.raises(ResumeError, match='another configuration'):
        other.start()
    assert core.checkpoint_path.exists()                # left as it is


def test_an_unreadable_checkpoint_is_set_aside_and_torn_writes_removed(tmp_path):
    run = tmp_path / 'run'
    run.mkdir()
    (run / 'checkpoint.pt').write_bytes(b'not a checkpoint')
    (run / 'checkpoint.pt.abc.tmp').write_bytes(b'torn')
    core, log, _ = intake(tmp_path)
    assert core.start() == 'a new run'
    assert not (run / 'checkpoint.pt').exists() and not (run / 'checkpoint.pt.abc.tmp').exists()
    assert len(list(run.glob('checkpoint.unreadable-*.pt'))) == 1
    assert 'cannot resume' in log.text() and 'unfinished checkpoint write' in log.text()


def test_the_stats_row_counts_the_last_hundred_results(tmp_path):
    core, _, _ = intake(tmp_path)
    core.start()
    assert summary(core) == 'no transition received'
    core.take([transition(0)])
    for outcome in [outcomes.GOAL] * 150 + [outcomes.COLLISION] * 25:
        core.result(outcome, 1.0)
    row = stats_row(core, 12.345)
    assert row['episodes'] == 175 and row['success_rate'] == 0.75
    assert row['collision_rate'] == 0.25 and row['wall_time'] == 12.35
    assert summary(core).startswith('1 transitions, 0 updates, policy v0')


def test_the_intake_config_comes_from_the_trainer_parameters_by_name():
    from rl_nav_agent.nodes.trainer_params import PARAMS
    from rl_nav_common.param_table import defaults
    values = {**defaults(PARAMS), 'max_intake_lag': 1.5, 'demonstration_bags': ['', 'a.mcap']}
    cfg = intake_config(values)
    assert cfg.max_intake_lag == 1.5 and cfg.demonstration_bags == ('a.mcap',)
    assert cfg.warm_start_bags == ()


def test_her_relabels_with_the_layouts_a_transition_carries_and_says_when_it_cannot(tmp_path):
    """Transitions of an agent's own episode (NavTask) are relabelled with the layouts they
    carry; ones without a reward layout (a recording from before the field) are learned
    from but not relabelled, and ones whose layouts do not describe them are named."""
    from rl_nav_agent.core.observation import ObservationConfig
    from rl_nav_agent.core.task import TaskConfig
    from rl_nav_agent.training.learner import HER_K
    obs_cfg, task = ObservationConfig(sectors=4, passage_radius=0.0), TaskConfig()
    core, log, _ = intake(tmp_path, her=True)
    core.start()

    def agent_step(seq, reward_layout, reward_delta=0.0, ends=False):
        # a robot 0.4 m nearer the goal after each step (beyond the goal tolerance, so every
        # drawn goal gives a copy): goal features as the agent computes them, reward as the
        # task gives (plus reward_delta)
        from rl_nav_agent.core.observation import goal_features
        pose, nxt, goal = (0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (2.0, 0.0)
        obs = np.zeros(obs_cfg.dim, np.float32)
        obs[4:7] = goal_features(pose, goal, obs_cfg)
        t = transition(seq, obs_dim=obs_cfg.dim, layout=obs_cfg.layout,
                       reward=0.4 - task.step_cost + reward_delta)
        t.observation, t.episode_id, t.truncated = obs, seq // 2, ends
        t.pose, t.next_pose, t.goal, t.reward_layout = pose, nxt, goal, reward_layout
        return t

    core.take([agent_step(0, task.reward_layout), agent_step(1, task.reward_layout, ends=True)])
    her = core.learner.her
    assert her.relabelled == 2 * HER_K and her.mismatches == 0 and her.unlabelled == 0
    assert len(core.learner.buffer) == 2 + 2 * HER_K      # HER_K future goals for each
    core.take([agent_step(2, ''), agent_step(3, '', ends=True)])
    assert her.unlabelled == 2 and len(core.learner.buffer) == 2 + 2 * HER_K + 2
    assert 'HER: 2 transition(s) so far learned from but not relabelled (no reward_layout)' \
        in log.text()
    core.take([agent_step(4, task.reward_layout, reward_delta=5.0, ends=True)])
    assert her.mismatches == 1
    assert "recomputed with reward layout 'dense:t0.3p1g10c10s0.01'" in log.text()
