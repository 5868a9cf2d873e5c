"""core/plan_wait.py: a lockstep step waits (wall time) for a fresh plan, and no longer."""

from rl_nav_agent.core.plan import PlanFollower
from rl_nav_agent.core.plan_wait import PlanWait

S = 1_000_000_000      # ns


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_step_waits_for_a_fresh_plan_and_goes_at_once_when_it_comes():
    clock, said = Clock(), []
    wait = PlanWait(0.3, said.append, clock)
    follower = PlanFollower(1.5, int(1.5 * S))
    assert wait.holds('', follower, 10 * S, since_ns=10 * S)      # none yet this episode
    clock.now += 0.1
    assert wait.holds('', follower, 10 * S, since_ns=10 * S)
    follower.take([(0.0, 0.0), (1.0, 0.0)], 10 * S)               # the planner answers
    assert not wait.holds('', follower, 10 * S, since_ns=10 * S)
    assert not wait.holds('', follower, int(11.5 * S), since_ns=10 * S)   # 1.5 s: still fresh
    assert wait.holds('', follower, int(11.6 * S), since_ns=10 * S)       # stale: wait again
    follower.take(follower.points[:0], int(11.6 * S))      # an empty plan is an answer too
    assert not wait.holds('', follower, int(11.6 * S), since_ns=10 * S)
    assert said == []


def test_a_plan_of_the_last_episode_is_not_fresh():
    follower = PlanFollower(1.5, 0)            # no timeout: any plan of this episode will do
    follower.take([(0.0, 0.0), (1.0, 0.0)], 5 * S)
    wait = PlanWait(0.3, clock=Clock())
    assert wait.holds('', follower, 60 * S, since_ns=6 * S)
    assert not wait.holds('', follower, 60 * S, since_ns=5 * S)


def test_without_an_answer_it_gives_up_once_and_says_so_until_the_next_plan():
    clock, said = Clock(), []
    wait = PlanWait(0.3, said.append, clock)
    follower = PlanFollower(1.5, int(1.5 * S))
    assert wait.holds('robot_1', follower, 2 * S)
    clock.now += 0.31
    assert not wait.holds('robot_1', follower, 2 * S)              # waited long enough
    assert len(said) == 1 and 'robot_1: no fresh plan within plan_wait (0.3 s' in said[0]
    for step in range(3, 10):                  # no crawl: the next steps go at once
        assert not wait.holds('robot_1', follower, step * S)
    assert wait.holds('robot_2', follower, 2 * S)                  # robots apart
    follower.take([(0.0, 0.0)], 10 * S)
    assert not wait.holds('robot_1', follower, 10 * S)
    assert wait.holds('robot_1', follower, 12 * S)                 # waiting again
    assert len(said) == 1


def test_a_plan_that_comes_stale_after_giving_up_is_waited_on_again():
    """A planner that fell behind (its plan for step 2 came at step 5): the steps wait for
    it again, and it catches up with the simulator held."""
    clock, said = Clock(), []
    wait = PlanWait(0.3, said.append, clock)
    follower = PlanFollower(1.5, int(1.5 * S))
    assert wait.holds('', follower, 2 * S)
    clock.now += 0.31
    assert not wait.holds('', follower, 2 * S) and len(said) == 1     # given up
    assert not wait.holds('', follower, 4 * S)
    follower.take([(0.0, 0.0)], 2 * S)                     # late: stale at step 5
    assert wait.holds('', follower, 5 * S)                 # waits for the planner again
    follower.take([(0.0, 0.0)], 5 * S)                     # caught up
    assert not wait.holds('', follower, 5 * S)


def test_zero_never_waits():
    assert not PlanWait(0.0, clock=Clock()).holds('', PlanFollower(1.5, 0), 10 * S)
