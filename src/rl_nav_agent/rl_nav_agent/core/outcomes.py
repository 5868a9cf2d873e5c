"""Episode outcome codes, with the names reports print. They are the values of the
rl_nav_msgs/EpisodeResult OUTCOME_* constants (src/rl_nav_agent/test/test_outcomes.py holds the two
together), written here so that the cores need no message package."""

GOAL = 0          # robot within the goal tolerance
COLLISION = 1     # contact with an obstacle or wall
TIMEOUT = 2       # step limit reached (truncation)
ABORTED = 3       # ended from outside (a reset by someone else, a simulator restart, ...)

NAMES = {GOAL: 'goal', COLLISION: 'collision', TIMEOUT: 'timeout', ABORTED: 'aborted'}


def name(outcome: int) -> str:
    return NAMES.get(outcome, str(outcome))
