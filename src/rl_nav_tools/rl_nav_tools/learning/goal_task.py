"""A gymnasium goal environment (gymnasium-robotics' FetchReach on MuJoCo by default) as a
task of core_training.train: the trainer's own learners and the agent's own Policy learn
it through the same loop as navigation, and HER relabels with the environment's own
`compute_reward`.

    task = GoalTask('FetchReach-v4', seed=0)
    policy, curve = core_training.train(LearnerConfig(her=True, ...), 20_000, env=task)

The dict observation is flattened in stable-baselines3's MultiInputPolicy order (its keys
sorted: achieved_goal, desired_goal, observation), so both learn from the same vector. A
relabelled copy of a step aims at the goal a later step of its episode achieved (HER's
'future' strategy, core/her.py): the desired-goal part of both observations is replaced and
the reward is `compute_reward(achieved goal after the step, new goal, info)`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rl_nav_common.episodes import EVAL_SEED_BASE, eval_seeds

KEYS = ('achieved_goal', 'desired_goal', 'observation')
FETCH_REACH = 'FetchReach-v4'


def make_env(env_id: str = FETCH_REACH):
    """gymnasium.make of a gymnasium-robotics environment (ImportError naming what to
    install when it is missing)."""
    import gymnasium as gym
    try:
        import gymnasium_robotics
    except ImportError as exc:      # pragma: no cover - an install without requirements.txt
        raise ImportError(f'{env_id} needs gymnasium-robotics and mujoco (requirements.txt: '
                          f'pip install -r requirements.txt -c constraints.txt)') from exc
    gym.register_envs(gymnasium_robotics)
    return gym.make(env_id)


@dataclass
class GoalStep:
    obs: np.ndarray
    act: np.ndarray
    reward: float
    next_obs: np.ndarray
    terminated: bool
    next_achieved: np.ndarray
    info: dict


class EnvironmentGoals:
    """HER's goals in a goal environment (core/her.py's HindsightRelabeller takes it): a
    hindsight record is (episode id, achieved goal after the step, info)."""

    def __init__(self, compute_reward, goal: slice):
        self.compute_reward, self.goal = compute_reward, goal

    def step(self, arrays, reward: float, terminated: bool, record):
        episode_id, next_achieved, info = record
        obs, act, next_obs = arrays
        return int(episode_id), GoalStep(obs, act, reward, next_obs, terminated,
                                         np.asarray(next_achieved, np.float64), info)

    def reward(self, step: GoalStep, goal) -> float:
        return float(self.compute_reward(step.next_achieved, np.asarray(goal), step.info))

    def relabel(self, step: GoalStep, future: GoalStep):
        goal = future.next_achieved
        obs, nxt = step.obs.copy(), step.next_obs.copy()
        obs[self.goal] = goal
        nxt[self.goal] = goal
        # the environment's own termination stands (a time limit, never the goal, in Fetch)
        return obs, step.act, self.reward(step, goal), nxt, step.terminated

    @staticmethod
    def already_reached(step: GoalStep, future: GoalStep) -> bool:
        """Never: a goal environment's episode goes on at its goal (FetchReach's ends at its
        time limit), so a copy toward a goal reached from the start is a state it shows."""
        return False

    def check(self, step: GoalStep):
        recomputed = self.reward(step, step.obs[self.goal])
        if not np.isclose(recomputed, step.reward, atol=1e-6):
            return (f'reward {step.reward} sent, {recomputed} from compute_reward on the '
                    'desired goal of the observation')
        return None


class GoalTask:
    """reset() / step() like NavTask; actions in [-1, 1]^act_dim, the environment's own
    action space (ValueError for one that is not)."""

    def __init__(self, env_id: str = FETCH_REACH, seed: int = 0):
        self.env_id = env_id
        self.env = make_env(env_id)
        space = self.env.action_space
        if not (np.all(space.low == -1.0) and np.all(space.high == 1.0)):
            raise ValueError(f'{env_id}: actions must lie in [-1, 1], its space is {space}')
        self.act_dim = int(space.shape[0])
        sizes = [int(self.env.observation_space[k].shape[0]) for k in KEYS]
        self.obs_dim = sum(sizes)
        self.goals = EnvironmentGoals(self.env.unwrapped.compute_reward,
                                      slice(sizes[0], sizes[0] + sizes[1]))
        self.rng = np.random.default_rng([seed, 11])
        self.episode = 0
        self._record = None

    @staticmethod
    def flatten(observation: dict) -> np.ndarray:
        return np.concatenate([np.asarray(observation[k], np.float32).ravel() for k in KEYS])

    def reset(self, seed: int | None = None) -> np.ndarray:
        """The next episode (reset seed `seed`, else a training seed below the held-out
        ones)."""
        seed = int(self.rng.integers(0, EVAL_SEED_BASE)) if seed is None else seed
        observation, _ = self.env.reset(seed=seed)
        self.episode += 1
        return self.flatten(observation)

    def step(self, action):
        """(obs, reward, terminated, truncated, success): success is the info's
        is_success."""
        observation, reward, terminated, truncated, info = self.env.step(
            np.asarray(action, np.float32))
        self._record = (self.episode, np.array(observation['achieved_goal']), info)
        return (self.flatten(observation), float(reward), bool(terminated), bool(truncated),
                bool(info.get('is_success', False)))

    def hindsight_record(self) -> tuple:
        return self._record

    def rollout(self, policy, seed: int, gamma: float = 1.0) -> tuple:
        """One episode of the policy's mean action from reset seed `seed`: (first
        observation, return discounted by gamma, is_success at the last step)."""
        obs = first = self.reset(seed)
        done, ret, discount, success = False, 0.0, 1.0, False
        while not done:
            obs, reward, term, trunc, success = self.step(
                policy.act(obs, deterministic=True)[0])
            ret, discount, done = ret + discount * reward, discount * gamma, term or trunc
        return first, ret, success

    def evaluate(self, policy, episodes: int) -> dict:
        """The policy's mean action on the first `episodes` held-out seeds, in an
        environment of its own: success is is_success at an episode's last step, as
        stable-baselines3's evaluation counts it."""
        env = GoalTask(self.env_id)
        successes = sum(env.rollout(policy, seed)[2] for seed in eval_seeds(episodes))
        env.env.close()
        return {'success': successes / episodes}


def critic_probe(gamma: float, episodes: int = 20, env_id: str = FETCH_REACH):
    """A probe for core_training.train (TD3 and DDPG): at each evaluation, the first
    critic's estimate Q(s0, a0) of the deterministic policy's first step (the critic the
    actor climbs) against the discounted return the episode then gets, averaged over the
    first `episodes` held-out seeds (benchmarks/fetch_reach.py). A FetchReach episode is 50
    steps and its return is cut there, where the critic bootstraps on: at gamma 0.95 the cut
    is worth at most 0.95^50 x 20 = 1.5 of the return. How far the estimate lies above
    the return is the overestimation the course ascribes to DDPG, which TD3's twin critics
    correct (Fujimoto et al. 2018)."""
    import torch

    def probe(learner, policy) -> dict:
        task = GoalTask(env_id)
        firsts, returns, _ = zip(*(task.rollout(policy, seed, gamma)
                                   for seed in eval_seeds(episodes)))
        task.env.close()
        states = learner.scaled({'obs': torch.as_tensor(np.array(firsts))})['obs']
        with torch.no_grad():
            q = learner.algo.q(states, learner.algo.actor(states))[0]
        return {'q_estimate': round(float(q.mean()), 3),
                'true_return': round(float(np.mean(returns)), 3)}
    return probe
