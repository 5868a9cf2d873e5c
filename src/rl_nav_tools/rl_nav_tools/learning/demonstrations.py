"""Expert demonstrations: the map-aware expert (expert.py) drives the navigation task
(nav_task.py: the agent's own observation, reward and episode code over the simulator
core) on training seeds, and its transitions are written to a rosbag2 bag of
rl_nav_msgs/TransitionBatch, the recorder's format, which `trainer_node` reads with
`warm_start_bags` (and, with `demo_fraction` > 0, keeps as demonstrations).

    demonstrations --episodes 60 --out runs/demo/demonstrations
    demonstrations --episodes 60 --noise 0.2 --seed 3 --out /tmp/demos --world maze
    demonstrations --episodes 200 --workers 2 --out /tmp/demos     # two processes

Every episode runs to its end, whatever the outcome (a collision is a lesson too); the
summary line gives the expert's own success rate. Episode seeds are training seeds
(never the held-out evaluation seeds) drawn from --seed.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from rl_nav_agent.core import outcomes
from rl_nav_agent.core.episode import Transition
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import TaskConfig
from rl_nav_common.episodes import EVAL_SEED_BASE
from rl_nav_tools.learning.expert import Expert
from rl_nav_tools.learning.nav_task import NavTask

TOPIC = '/demonstrations'
BATCH = 'rl_nav_msgs/msg/TransitionBatch'
ROBOT_ID = 'expert'


@dataclass
class Record(Transition):
    """The agent's own transition record (core/episode.py) with what a bag's
    rl_nav_msgs/Transition adds: who published it, its sequence number and its stamp."""
    robot_id: str = ROBOT_ID
    sequence: int = 0
    stamp_ns: int = 0


@dataclass
class Summary:
    episodes: int = 0
    transitions: int = 0
    outcomes: dict = field(default_factory=dict)

    @property
    def success(self) -> float:
        return self.outcomes.get('goal', 0) / max(self.episodes, 1)


def episode_seeds(episodes: int, seed: int) -> list[int]:
    """The training seeds of the demonstration episodes drawn from `seed`."""
    rng = np.random.default_rng([seed, 17])
    return [int(s) for s in rng.integers(0, EVAL_SEED_BASE, episodes)]


def _episodes(job) -> list[tuple[list[Record], str]]:
    """Run the expert over some episodes: [(records, outcome name)] in order. Each episode's
    action noise comes from its own generator ([seed, 17, episode]), so an episode is the
    same whichever process runs it and with whichever others."""
    indices, seeds, seed, noise, world, obs_cfg, task_cfg = job
    env = NavTask(world, seed=seed, obs_cfg=obs_cfg, task_cfg=task_cfg)
    expert = Expert(env.task_cfg)
    out = []
    for episode, episode_seed in zip(indices, seeds):
        rng = np.random.default_rng([seed, 17, episode])
        obs = env.reset(episode_seed)
        expert.plan(env.sim.arenas[0].world, env.sim.goals[0], env.sim.robot_cfg.radius)
        records, t0 = [], env.sim.time
        while True:
            action = expert.act(env.poses[-1])
            if noise > 0:
                action = np.clip(action + rng.normal(0.0, noise, 2), -1, 1)
            action = action.astype(np.float32)
            nxt, reward, term, trunc, outcome = env.step(action)
            tr = env.transitions[0]
            records.append(Record(
                episode, len(records), obs, action, float(reward), nxt, bool(term),
                bool(trunc), policy_version=0, log_prob=math.nan, value=math.nan,
                pose=tr.pose, next_pose=tr.next_pose, goal=tr.goal,
                stamp_ns=int(round((env.sim.time - t0) * 1e9))))
            obs = nxt
            if term or trunc:
                out.append((records, outcomes.NAMES.get(outcome, str(outcome))))
                break
    return out


def expert_transitions(episodes: int, seed: int = 0, noise: float = 0.1,
                       world: str = 'random_obstacles',
                       obs_cfg: ObservationConfig = ObservationConfig(),
                       summary: Summary | None = None, task_cfg: TaskConfig = TaskConfig(),
                       workers: int = 1):
    """Yield the expert's transitions (Record) over `episodes` training episodes; Gaussian
    noise of std `noise` is added to its actions (clipped to [-1, 1]), and the transition
    records the action actually executed.
    workers > 1 runs the episodes in that many processes (spawned: safe beside rclpy);
    the records are the same, in the same order, for any number of workers. A record's
    stamp is its time within its episode (write_bag lays the episodes end to end)."""
    if workers < 1:
        raise ValueError(f'workers must be >= 1, got {workers}')
    summary = summary if summary is not None else Summary()
    seeds = episode_seeds(episodes, seed)
    chunk = max(1, min(10, math.ceil(episodes / max(workers, 1))))
    jobs = [(range(i, min(i + chunk, episodes)), seeds[i:i + chunk], seed, noise, world,
             obs_cfg, task_cfg) for i in range(0, episodes, chunk)]
    pool = None
    if workers > 1 and len(jobs) > 1:
        import concurrent.futures
        import multiprocessing
        pool = concurrent.futures.ProcessPoolExecutor(
            min(workers, len(jobs)), mp_context=multiprocessing.get_context('spawn'))
        done = pool.map(_episodes, jobs)
    else:
        done = map(_episodes, jobs)
    sequence = 0
    try:
        for part in done:
            for records, outcome in part:
                for r in records:
                    r.sequence = sequence
                    sequence += 1
                    summary.transitions += 1
                    yield r
                summary.outcomes[outcome] = summary.outcomes.get(outcome, 0) + 1
                summary.episodes += 1
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)


def write_bag(path, records, per_message: int = 64, layout: str = '',
              reward_layout: str = '') -> int:
    """Write records as TransitionBatch messages to a new bag at path; returns how many.
    layout, reward_layout: the records' ObservationConfig.layout and TaskConfig.reward_layout
    (as an agent stamps its transitions; HER needs both)."""
    from rl_nav_agent.bags.typestore import make_typestore
    from rl_nav_agent.bags.writer import SplitBagWriter
    store = make_typestore()
    types = store.types
    Time, Header = types['builtin_interfaces/msg/Time'], types['std_msgs/msg/Header']
    Transition, Batch = types['rl_nav_msgs/msg/Transition'], types[BATCH]
    writer = SplitBagWriter(path, store, 'mcap')
    writer.add_topic(TOPIC, BATCH)
    pending, count, last_ns, base = [], 0, 0, 0

    def flush():
        if pending:
            msg = Batch(header=pending[-1].header, transitions=list(pending))
            writer.write(TOPIC, last_ns, bytes(store.serialize_cdr(msg, BATCH)))
            pending.clear()

    for r in records:
        # a demonstration is stamped with its time within its episode: episodes are laid
        # end to end so that the bag's timeline increases
        if r.step == 0:
            base = last_ns + 1
        last_ns = max(last_ns + 1, base + r.stamp_ns)
        stamp = Time(sec=last_ns // 10 ** 9, nanosec=last_ns % 10 ** 9)
        pending.append(Transition(
            header=Header(stamp=stamp, frame_id=''), robot_id=r.robot_id,
            publisher_id='expert', observation_layout=layout, reward_layout=reward_layout,
            episode_id=r.episode_id, step=r.step, sequence=r.sequence,
            observation=np.asarray(r.observation, np.float32),
            action=np.asarray(r.action, np.float32), reward=float(r.reward),
            next_observation=np.asarray(r.next_observation, np.float32),
            terminated=bool(r.terminated), truncated=bool(r.truncated),
            policy_version=0, log_prob=math.nan, value=math.nan,
            pose=np.asarray(r.pose, np.float32), next_pose=np.asarray(r.next_pose, np.float32),
            goal=np.asarray(r.goal, np.float32)))
        count += 1
        if len(pending) >= per_message:
            flush()
    flush()
    writer.close()
    return count


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--episodes', type=int, default=200)
    ap.add_argument('--out', required=True, help='bag folder to create (must not exist)')
    ap.add_argument('--seed', type=int, default=0, help='seed of episode seeds and noise')
    ap.add_argument('--noise', type=float, default=0.1, help='action noise std')
    ap.add_argument('--world', default='random_obstacles')
    ap.add_argument('--sectors', type=int, default=ObservationConfig().sectors)
    ap.add_argument('--workers', type=int, default=1, help='processes that run the '
                    'episodes (the bag is the same for any number)')
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    if out.exists() and any(out.iterdir()):
        print(f'demonstrations: {out} exists and is not empty; not overwriting',
              file=sys.stderr)
        return 2
    t0, summary = time.monotonic(), Summary()
    obs_cfg = ObservationConfig(sectors=args.sectors)
    if args.workers < 1:
        ap.error(f'--workers must be >= 1, got {args.workers}')
    records = expert_transitions(args.episodes, args.seed, args.noise, args.world, obs_cfg,
                                 summary, workers=args.workers)
    write_bag(out, records, layout=obs_cfg.layout, reward_layout=TaskConfig().reward_layout)
    print(json.dumps({'bag': str(out), 'episodes': summary.episodes,
                      'transitions': summary.transitions,
                      'expert_success': round(summary.success, 3),
                      'outcomes': summary.outcomes,
                      'seconds': round(time.monotonic() - t0, 1)}), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
