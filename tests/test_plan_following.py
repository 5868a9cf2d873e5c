"""The shipped policy in the large worlds, in the simulator core (nav_task.py, as
benchmarks/plan_following.py measures it): on held-out seeds where it times out steering
for the goal alone, it reaches the goal along a plan made on the world's map, and in mazes
along a plan made on nothing but its own scans (core/scan_map.py); and the planner on
sim_node's map message keeps the footprint clear of the world's geometry and finds a path
exactly when the expert's field says one exists."""

import numpy as np
import pytest

from rl_nav_agent.core.observation import parse_layout
from rl_nav_agent.core.plan import GridPlanner
from rl_nav_agent.core.policy import Policy
from rl_nav_agent.core.policy_file import load_policy
from rl_nav_agent.core.task import TaskConfig
from rl_nav_common.episodes import eval_seeds
from rl_nav_sim.environment.occupancy import occupancy_grid
from rl_nav_sim.environment.planning import CostToGo
from rl_nav_sim.environment.sampling import clearance
from rl_nav_sim.physics.simulator import Simulator
from rl_nav_tools.learning.core_training import evaluate
from test_planner_node import MAZE_TIMEOUTS, SEEDS


@pytest.fixture(scope='module')
def shipped():
    bundle, _ = load_policy('policies/sac_random_obstacles.npz')
    policy = Policy(bundle.obs_dim, bundle.act_dim)
    policy.load(bundle)
    return policy, parse_layout(bundle.observation_layout)


def test_a_plan_takes_the_shipped_policy_to_goals_it_times_out_on_alone(shipped):
    policy, obs_cfg = shipped
    task = TaskConfig(max_steps=1500)
    alone = evaluate(policy, len(SEEDS), obs_cfg, 'maze_large', task, seeds=SEEDS)
    along = evaluate(policy, len(SEEDS), obs_cfg, 'maze_large', task, seeds=SEEDS,
                     plan_lookahead=1.5)
    assert (alone['success'], alone['collision']) == (0.0, 0.0), alone    # timeouts
    assert (along['success'], along['collision']) == (1.0, 0.0), along


def test_a_plan_on_its_own_scans_takes_the_shipped_policy_out_of_mazes_it_times_out_in(
        shipped):
    policy, obs_cfg = shipped
    alone = evaluate(policy, len(MAZE_TIMEOUTS), obs_cfg, 'maze', seeds=MAZE_TIMEOUTS)
    along = evaluate(policy, len(MAZE_TIMEOUTS), obs_cfg, 'maze', seeds=MAZE_TIMEOUTS,
                     plan_lookahead=1.5, plan_source='scans')
    assert (alone['success'], alone['collision']) == (0.0, 0.0), alone    # timeouts
    assert (along['success'], along['collision']) == (1.0, 0.0), along
    with pytest.raises(ValueError, match='plan_source'):
        evaluate(policy, 1, obs_cfg, 'maze', plan_lookahead=1.5, plan_source='lidar')


@pytest.mark.parametrize('world', ['maze_large', 'office_large'])
def test_plans_on_the_map_keep_clear_and_exist_where_the_expert_finds_a_path(world):
    sim = Simulator(world, seed=0)
    radius = sim.robot_cfg.radius
    for seed in eval_seeds(10):
        result = sim.reset(0, seed=seed)
        w = sim.world_of(0)
        cells, origin = occupancy_grid(w, 0.05)
        planner = GridPlanner(cells, origin, 0.05, radius)
        assert planner.set_goal(result.goal) is None, seed
        points = planner.plan(result.start[:2])
        expert = CostToGo(w, result.goal, radius)
        assert (len(points) > 0) == expert.reachable(result.start[:2]), seed
        assert len(points) > 0, seed                       # every episode is solvable
        assert clearance(w, points[:-1]).min() >= radius, seed
        length = np.hypot(*np.diff(points, axis=0).T).sum()
        assert length >= np.hypot(*(np.subtract(result.goal, result.start[:2]))) - 0.1
