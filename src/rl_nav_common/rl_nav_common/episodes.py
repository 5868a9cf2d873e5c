"""Held-out evaluation seeds: the one place they are defined.

Training episodes draw their seeds from [0, EVAL_SEED_BASE); evaluation uses the
EVAL_EPISODES seeds from EVAL_SEED_BASE on, which training never draws.
"""

EVAL_SEED_BASE = 1_000_000
EVAL_EPISODES = 100
EVAL_SEEDS = tuple(range(EVAL_SEED_BASE, EVAL_SEED_BASE + EVAL_EPISODES))


def eval_seeds(n: int) -> list[int]:
    """The first n held-out seeds."""
    if not 0 <= n <= EVAL_EPISODES:
        raise ValueError(f'there are {EVAL_EPISODES} held-out seeds, asked for {n}')
    return list(EVAL_SEEDS[:n])
