"""Held-out evaluation seeds and validation seeds: the one place they are defined.

Training episodes draw their seeds from [0, EVAL_SEED_BASE); evaluation uses the
EVAL_EPISODES seeds from EVAL_SEED_BASE on, which training never draws. The demo's early
stop checks a policy on validation seeds (from VALIDATION_SEED_BASE on): neither drawn in
training nor graded, so stopping on them selects nothing on the evaluation's seeds.
"""

EVAL_SEED_BASE = 1_000_000
EVAL_EPISODES = 100
EVAL_SEEDS = tuple(range(EVAL_SEED_BASE, EVAL_SEED_BASE + EVAL_EPISODES))
VALIDATION_SEED_BASE = 2_000_000
VALIDATION_EPISODES = 100


def eval_seeds(n: int) -> list[int]:
    """The first n held-out seeds."""
    if not 0 <= n <= EVAL_EPISODES:
        raise ValueError(f'there are {EVAL_EPISODES} held-out seeds, asked for {n}')
    return list(EVAL_SEEDS[:n])


def validation_seeds(n: int) -> list[int]:
    """The first n validation seeds."""
    if not 0 <= n <= VALIDATION_EPISODES:
        raise ValueError(f'there are {VALIDATION_EPISODES} validation seeds, asked for {n}')
    return list(range(VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + n))
