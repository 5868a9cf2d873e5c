import pathlib
import sys

import torch

# The agent's cores are pure Python + torch: test them from the source tree.
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
torch.set_num_threads(1)
