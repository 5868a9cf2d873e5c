"""The trainer without ROS: what arrives (transition batches, episode results), what it
admits, when it updates, publishes and checkpoints. trainer_node converts messages and
wires timers around it; everything here is unit-tested without DDS
(src/rl_nav_agent/test/test_intake.py).

- Admission: a batch over `max_batch_bytes` (checked before it is read) or with more than
  `max_batch_transitions` transitions is dropped whole; the first usable transition tells
  the learner's dimensions; the first stated observation layout is the run's, and
  transitions of another layout are dropped (one network must not learn two meanings of
  its inputs); the learner validates the rest (shapes, finiteness). Every drop is counted
  and logged, throttled per kind, with the reason.
- Back-pressure: when the messages taken were published more than `max_intake_lag` s ago
  (the DDS source timestamp against this host's clock), the trainer takes without
  updating until it has caught up: short of CPU it learns less per step instead of
  letting DDS drop transitions past its queue.
- Versions: a new one every `publish_every` updates (off-policy) or after every update
  (on-policy); resumed from a checkpoint, they continue above any the killed trainer may
  have published after it (at most `checkpoint_every + max_updates_per_tick` updates).
- Checkpoints: every `checkpoint_every` updates, or `checkpoint_period` s after the last
  when there was an update since, written atomically (training/checkpoint.py).
"""

from __future__ import annotations

import collections
import dataclasses
import pathlib
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from rl_nav_common.complaints import kind_of
from rl_nav_agent.core.outcomes import COLLISION, GOAL
from rl_nav_agent.core.weights import PolicyBundle
from rl_nav_agent.training.checkpoint import save_checkpoint
from rl_nav_agent.training.learner import LearnerConfig, make_learner
from rl_nav_agent.training.resume import ResumeError, remove_torn_writes, resumable  # noqa: F401
from rl_nav_agent.training.validation import usable, why_unusable


@dataclass(frozen=True)
class IntakeConfig:
    """Field names are trainer_node's parameter names (trainer_params.intake_config), but for
    the intake's own limits (max_batch_bytes and the last two), which are not parameters:
    the node runs with these defaults, unit tests set them small."""
    run_dir: str = 'runs/default'
    resume: bool = True
    publish_every: int = 200
    checkpoint_every: int = 2_000
    checkpoint_period: float = 60.0
    max_intake_lag: float = 5.0
    warm_start_bags: tuple = ()
    demonstration_bags: tuple = ()
    # a TransitionBatch of more serialised bytes is dropped whole, and logged, before it is
    # read (a huge one would otherwise become Python objects first); 16 transitions of the
    # default observation are about 10 kB
    max_batch_bytes: int = 8_000_000
    max_updates_per_tick: int = 4       # a tick's updates; transitions are taken between
    max_batch_transitions: int = 4096   # a TransitionBatch with more is dropped whole


def outcome_rates(outcomes) -> tuple[float, float]:
    n = max(len(outcomes), 1)
    return (round(list(outcomes).count(GOAL) / n, 4),
            round(list(outcomes).count(COLLISION) / n, 4))


class Intake:
    def __init__(self, learner_cfg: LearnerConfig, cfg: IntakeConfig, logger, complaints,
                 publish: Callable[[PolicyBundle], None], clock=time.monotonic):
        """logger: info / warning / error; complaints: rl_nav_common.complaints.Complaints;
        publish: sends a policy bundle to the agents."""
        self.learner_cfg, self.cfg = learner_cfg, cfg
        self.log, self.complaints, self.publish, self.clock = logger, complaints, publish, clock
        self.run_dir = pathlib.Path(cfg.run_dir)
        self.checkpoint_path = self.run_dir / 'checkpoint.pt'
        self.learner = None
        self.results = collections.deque(maxlen=100)     # (outcome, return) of the last 100
        self.episodes = 0
        self.dropped = 0                # transitions dropped before the learner saw them
        self.layout_dropped = 0         # ... of another observation layout
        self.dropped_batches = 0        # batches over max_batch_bytes, dropped unread
        self.catch_up_ticks = 0
        self.last_published = self.last_checkpoint = 0
        self._lag, self._taken = 0.0, False
        self._checkpoint_time = clock()

    # ---- start ------------------------------------------------------------------------
    def start(self) -> str:
        """Prepare the run folder, resume from its checkpoint or start from the bags; a
        line saying which. ResumeError for a checkpoint of another configuration."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        remove_torn_writes(self.checkpoint_path, self.log)
        resumed = (resumable(self.checkpoint_path, self.learner_cfg, self.log)
                   if self.cfg.resume and self.checkpoint_path.exists() else None)
        if resumed is not None:
            self.make_learner(resumed.obs_dim, resumed.act_dim, learner=resumed)
            self.last_published = self.last_checkpoint = resumed.updates
            resumed.version += self.cfg.checkpoint_every + self.cfg.max_updates_per_tick
            self.publish_new_version()
            return (f'resumed at {resumed.updates} updates and {resumed.env_steps} '
                    f'transitions as policy v{resumed.version}')
        bags = [b for b in (*self.cfg.warm_start_bags, *self.cfg.demonstration_bags) if b]
        if bags:   # the bags' transitions tell the dimensions, and their layout the run's
            from rl_nav_agent.bags.replay import iter_transitions
            first = next(iter_transitions(bags), None)
            if first is None:
                self.log.warning(f'bags {bags}: no transition recorded')
            else:
                self.make_learner(len(first.observation), len(first.action))
                self.learner.observation_layout = getattr(first, 'observation_layout', '')
        return 'a new run'

    def make_learner(self, obs_dim: int, act_dim: int, learner=None):
        self.learner = learner or make_learner(self.learner_cfg, obs_dim, act_dim)
        # demonstrations with demo_fraction 0 would never be sampled: a plain warm start then
        as_demos = self.learner_cfg.demo_fraction > 0
        for name, bags, into_replay in (
                ('warm_start_bags', self.cfg.warm_start_bags, True),
                ('demonstration_bags', self.cfg.demonstration_bags, not as_demos)):
            bags = [b for b in bags if b]
            if bags and self.learner.on_policy:
                self.log.warning(f'{name} ignored: on-policy learners use only their own '
                                 'current data')
            elif bags:
                from rl_nav_agent.bags.replay import iter_transitions
                n, bad = self.learner.demonstrate(iter_transitions(bags), into_replay)
                what = ('replay buffer warm-started with {} transitions' if into_replay
                        else 'kept {} demonstration transitions')
                self.log.info(what.format(n) + f' from {bags}'
                              + (f' ({bad} unusable ones skipped)' if bad else ''))
        if self.learner.on_policy and self.learner.version == 0:
            self.publish_new_version()    # on-policy: agents must act with version 1

    # ---- admission --------------------------------------------------------------------
    def refuse_size(self, nbytes: int) -> bool:
        """True (counted, logged) when a serialised batch is too big to read."""
        if nbytes <= self.cfg.max_batch_bytes:
            return False
        self._taken = True
        self.dropped_batches += 1
        self.complaints.warn('batch size', (
            f'dropped a TransitionBatch of {nbytes} bytes unread (more than max_batch_bytes '
            f'{self.cfg.max_batch_bytes}; {self.dropped_batches} so far)'))
        return True

    def take_batch(self, transitions, published_ns: int = 0, now_ns: int | None = None):
        """A TransitionBatch's transitions (dropped whole over max_batch_transitions)."""
        self.note_lag(published_ns, now_ns)
        cap = self.cfg.max_batch_transitions
        if len(transitions) > cap:
            self.dropped += len(transitions)
            self.complaints.warn('batch size', (
                f'dropped a TransitionBatch of {len(transitions)} transitions (more than '
                f'max_batch_transitions {cap})'))
            return
        self.take(transitions)

    def note_lag(self, published_ns: int, now_ns: int | None = None):
        """How long ago (wall s) the message now taken was published (0: not known)."""
        if published_ns:
            now_ns = time.time_ns() if now_ns is None else now_ns
            self._lag = (now_ns - published_ns) / 1e9
        self._taken = True

    def take(self, transitions):
        """Admit rl_nav_msgs/Transition-like records (see the module docstring)."""
        if not transitions:
            return
        if self.learner is None:   # the first usable transition tells the dimensions
            first = next((t for t in transitions if len(t.observation) and len(t.action)
                          and usable(len(t.observation), len(t.action), t.observation,
                                     t.action, t.reward, t.next_observation)), None)
            if first is None:
                self.dropped += len(transitions)
                self.complaints.warn('before the first', (
                    f'dropped {len(transitions)} unusable transition(s) from '
                    f'{transitions[-1].robot_id!r} before the first usable one (empty or '
                    'non-finite values, or observation and next observation of different '
                    'sizes)'))
                return
            self.make_learner(len(first.observation), len(first.action))
        transitions = self._same_layout(transitions)
        if not transitions:
            return
        her = getattr(self.learner, 'her', None)
        before = (her.mismatches, her.unlabelled) if her is not None else (0, 0)
        rejected = self.learner.take(transitions)
        if her is not None:
            complain_of_her(self.complaints, her, *before)
        if rejected:
            complain_of_rejected(self.complaints, self.learner, transitions, rejected)

    def _same_layout(self, transitions):
        learner = self.learner
        if not learner.observation_layout:
            stated = next((t.observation_layout for t in transitions
                           if getattr(t, 'observation_layout', '')), '')
            if stated:
                learner.observation_layout = stated
                first = transitions[0]
                self.log.info(f'observation layout {stated!r} (from '
                              f'{first.publisher_id or first.robot_id!r})')
        mine = ('', learner.observation_layout)
        keep = [t for t in transitions if getattr(t, 'observation_layout', '') in mine]
        if len(keep) < len(transitions):
            bad = next(t for t in transitions if getattr(t, 'observation_layout', '') not in mine)
            self.layout_dropped += len(transitions) - len(keep)
            self.complaints.warn('layout', (
                f'dropped {len(transitions) - len(keep)} transition(s) from '
                f'{bad.publisher_id or bad.robot_id!r} of observation layout '
                f'{bad.observation_layout!r}; this run learns {learner.observation_layout!r} '
                f'({self.layout_dropped} so far): that agent runs other observation '
                'parameters'))
        return keep

    def result(self, outcome: int, episode_return: float):
        self.episodes += 1
        self.results.append((outcome, episode_return))

    # ---- updates, versions, checkpoints -------------------------------------------------
    def tick(self):
        """One timer tick: at most max_updates_per_tick updates unless behind by more than
        max_intake_lag; a new version and a checkpoint when due."""
        if self.learner is None:
            return
        if not self._taken:
            self._lag = 0.0                 # nothing was waiting
        self._taken = False
        if 0 < self.cfg.max_intake_lag < self._lag:
            self.catch_up_ticks += 1
            self.complaints.warn('intake lag', (
                f'{self._lag:.1f} s behind the transitions it takes (more than max_intake_lag '
                f'{self.cfg.max_intake_lag} s): updates paused until it has caught up '
                f'({self.catch_up_ticks} ticks so far)'))
            return
        learner = self.learner
        n = min(learner.updates_due(), self.cfg.max_updates_per_tick)
        if n:
            learner.update(n)
            if learner.on_policy:
                self.publish_new_version()    # each on-policy update makes a new version
        u = learner.updates
        if u and not learner.on_policy and u - self.last_published >= self.cfg.publish_every:
            self.publish_new_version()
        if u and (u - self.last_checkpoint >= self.cfg.checkpoint_every or (
                u > self.last_checkpoint and 0 < self.cfg.checkpoint_period
                <= self.clock() - self._checkpoint_time)):
            self.save()

    def publish_new_version(self):
        self.publish(self.learner.new_policy_version())
        self.last_published = self.learner.updates

    def save(self):
        if self.learner is None:
            return
        save_checkpoint(self.checkpoint_path, self.learner.state())
        self.last_checkpoint = self.learner.updates
        self._checkpoint_time = self.clock()


def complain_of_her(complaints, her, mismatches: int, unlabelled: int):
    """Warn (throttled) when HER met transitions its layouts do not describe since its
    counts were mismatches and unlabelled."""
    if her.mismatches > mismatches:
        complaints.warn('her mismatch', (
            f'HER: {her.mismatches} checked transition(s) so far (the first and last of '
            'each episode) whose original goal is recomputed differently from what the '
            f'agent sent: {her.first_mismatch}; the agent stamps layouts that do not '
            'describe its observation or reward'))
    if her.unlabelled > unlabelled:
        complaints.warn('her unlabelled', (
            f'HER: {her.unlabelled} transition(s) so far learned from but not relabelled '
            f'({her.first_unlabelled}): HER needs the observation and reward layouts '
            'the agent stamps its transitions with (recordings from before '
            'reward_layout have none)'))


def complain_of_rejected(complaints, learner, transitions, rejected: int):
    """Warn (throttled per reason) that the learner rejected some of transitions, with the
    first reason found."""
    why = next((w for w in (why_unusable(
        learner.obs_dim, learner.act_dim, t.observation, t.action, t.reward,
        t.next_observation, t.log_prob if learner.on_policy else 0.0)
        for t in transitions) if w), 'unusable')
    t = transitions[-1]
    complaints.warn(kind_of('transition', why), (
        f'dropped {rejected} of {len(transitions)} transition(s) from '
        f'{t.robot_id!r} (up to seq {t.sequence}): {why}'))


def transitions_dropped(intake: Intake) -> int:
    """Every transition dropped on the way in: by admission here and by the learner."""
    learner = intake.learner
    return (learner.rejected + learner.dropped if learner else 0) + intake.dropped + \
        intake.layout_dropped


def stats_row(intake: Intake, wall_time: float) -> dict:
    """The metrics.csv row (also the TrainingStats message's figures)."""
    learner = intake.learner
    success, collision = outcome_rates([o for o, _ in intake.results])
    row = {'wall_time': round(wall_time, 2), 'env_steps': learner.env_steps,
           'gradient_steps': learner.updates, 'policy_version': learner.version,
           'episodes': intake.episodes, 'success_rate': success, 'collision_rate': collision,
           'mean_return': round(float(np.mean([r for _, r in intake.results]))
                                if intake.results else 0.0, 4),
           'updates_per_second': round(learner.updates_per_second, 1),
           'transitions_lost': learner.sequences.lost}
    row.update({k: round(v, 5) for k, v in learner.last_stats.items()})
    return row


def summary(intake: Intake) -> str:
    """The trainer's last log line."""
    learner = intake.learner
    if learner is None:
        return 'no transition received'
    return ', '.join([f'{learner.env_steps} transitions', f'{learner.updates} updates',
                      f'policy v{learner.version}', f'{learner.sequences.lost} lost',
                      f'checkpoint {intake.checkpoint_path}'])


def intake_config(values: dict) -> IntakeConfig:
    """The IntakeConfig of a parameter table's values (fields by name; bag lists as
    tuples)."""
    named = {f.name: values[f.name] for f in dataclasses.fields(IntakeConfig)
             if f.name in values}
    for bags in ('warm_start_bags', 'demonstration_bags'):
        named[bags] = tuple(b for b in named.get(bags, ()) if b)
    return IntakeConfig(**named)
