import pathlib
import sys

import numpy as np
import pytest
import torch

# The agent's cores are pure Python + torch: test them from the source tree.
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
torch.set_num_threads(1)


@pytest.fixture
def room_with_wall():
    """A 6 x 4 m room at 5 cm (rows = y, origin (0, 0)): walls round it and a wall at
    x = 3 m with a gap at the top (y 3.0 .. 3.8 m)."""
    cells = np.zeros((80, 120), np.int8)
    cells[[0, -1], :] = 100
    cells[:, [0, -1]] = 100
    cells[:60, 59:61] = 100
    return cells
