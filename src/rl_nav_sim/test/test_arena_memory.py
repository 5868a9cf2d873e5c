"""A new world per episode must not leave the old one behind (the soak found sim_node growing
by about 0.1 MB per reset: every obstacle shape ever made stayed attached to the space's
shared static body)."""

import gc
import weakref

import numpy as np

from rl_nav_sim.physics.simulator import Simulator


def test_resets_free_the_previous_worlds_shapes():
    sim = Simulator('random_obstacles', 1, seed=0)
    arena = sim.arenas[0]
    sim.reset(0, seed=1)
    old_shapes = [weakref.ref(s) for s in arena._static_shapes]
    counts = []
    for seed in range(2, 40):
        sim.reset(0, seed=seed)
        sim.step(np.array([[0.2, 0.3]]))
        counts.append(len(arena.space.shapes) - len(arena._static_shapes))
    gc.collect()
    assert all(ref() is None for ref in old_shapes)           # the first world's are gone
    assert len(set(counts)) == 1                              # robots only, beside the world
    assert len(arena.space.static_body.shapes) == 0
