import pathlib
import sys

# The simulator core is pure Python: test it from the source tree, without a ROS build.
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
