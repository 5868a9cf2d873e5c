"""Episode outcome codes: the rl_nav_msgs/EpisodeResult constants, their one source, with
the names reports print."""

from rl_nav_msgs.msg import EpisodeResult

GOAL = EpisodeResult.OUTCOME_GOAL_REACHED
COLLISION = EpisodeResult.OUTCOME_COLLISION
TIMEOUT = EpisodeResult.OUTCOME_TIMEOUT
ABORTED = EpisodeResult.OUTCOME_ABORTED

NAMES = {GOAL: 'goal', COLLISION: 'collision', TIMEOUT: 'timeout', ABORTED: 'aborted'}


def name(outcome: int) -> str:
    return NAMES.get(outcome, str(outcome))
