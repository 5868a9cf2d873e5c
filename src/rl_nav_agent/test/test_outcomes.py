"""core/outcomes.py's codes are rl_nav_msgs/EpisodeResult's OUTCOME_* constants."""

from rl_nav_agent.core import outcomes
from rl_nav_msgs.msg import EpisodeResult


def test_the_outcome_codes_are_the_message_constants():
    assert (outcomes.GOAL, outcomes.COLLISION, outcomes.TIMEOUT, outcomes.ABORTED) == (
        EpisodeResult.OUTCOME_GOAL_REACHED, EpisodeResult.OUTCOME_COLLISION,
        EpisodeResult.OUTCOME_TIMEOUT, EpisodeResult.OUTCOME_ABORTED)
    constants = {k for k in dir(EpisodeResult) if k.startswith('OUTCOME_')}
    assert len(constants) == len(outcomes.NAMES)
