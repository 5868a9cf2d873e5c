"""The demo's early stop, second half: before stopping, the policy the trainer sent last
is checked the way it will be graded, with its mean action, on validation seeds.

The two-window rule (stop_rule.py) reads the training episodes: the sampled policy, on
training seeds. That overestimates the grade (the deterministic policy on the held-out
seeds): a run stopped there at 95 % / 3 % evaluated at 92 %. `ValidationGate` runs the
latest weights in the simulator core (no ROS) on `episodes` validation seeds
(rl_nav_common.episodes: neither trained on nor graded) and lets the demo stop only when
they meet the target too. After a check that fails, the next one waits for `wait`
more episodes of training, so the demo does not spend its budget re-checking one policy.
"""

from __future__ import annotations

from rl_nav_common.episodes import validation_seeds


class ValidationGate:
    def __init__(self, target_success: float, target_collision: float, episodes: int,
                 wait: int, obs_cfg, task_cfg, world: str = 'random_obstacles'):
        if episodes < 0 or wait < 0:
            raise ValueError(f'episodes ({episodes}) and wait ({wait}) must be >= 0')
        self.seeds = validation_seeds(episodes)     # refuses more than there are
        self.target_success, self.target_collision = target_success, target_collision
        self.wait = wait
        self.obs_cfg, self.task_cfg, self.world = obs_cfg, task_cfg, world
        self.next_due = 0             # training episodes before the next check may run
        self.checks = []              # every check: version, episodes, rates, passed

    @property
    def enabled(self) -> bool:
        return bool(self.seeds)

    def due(self, episodes: int) -> bool:
        return episodes >= self.next_due

    def check(self, bundle, episodes: int) -> bool:
        """Evaluate `bundle` (a checked PolicyBundle) deterministically on the validation
        seeds after `episodes` training episodes; True when it meets the target. Without
        validation episodes (0) it passes at once: the two-window rule alone."""
        if not self.enabled:
            return True
        from rl_nav_agent.core.policy import Policy
        from rl_nav_tools.learning.core_training import evaluate
        policy = Policy(self.obs_cfg.dim, 2, backend='numpy')     # as agent_node acts
        policy.layout = self.obs_cfg.layout        # weights of another input are refused
        policy.load(bundle)
        rates = evaluate(policy, len(self.seeds), self.obs_cfg, self.world, self.task_cfg,
                         seeds=self.seeds)
        passed = (rates['success'] >= self.target_success
                  and rates['collision'] <= self.target_collision)
        self.checks.append({'policy_version': int(bundle.version), 'train_episodes': episodes,
                            'success': rates['success'], 'collision': rates['collision'],
                            'passed': passed})
        if not passed:
            self.next_due = episodes + self.wait
        return passed
