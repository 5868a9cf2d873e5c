"""Test session set-up: DDS stays on loopback, on a domain of our own."""

import os
import random

# Must happen before anything initialises rclpy.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
if 'ROS_DOMAIN_ID' not in os.environ:
    os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
os.environ.setdefault('PYTHONDONTWRITEBYTECODE', '1')

pytest_plugins = ['rosharness']


def pytest_collection_modifyitems(config, items):
    """Tests marked `long` first, in a stable sort (every xdist worker collects the same
    order, as xdist requires). xdist deals the first tests out in turn, so the longest runs
    start at once on both workers instead of one of them ending the pass alone."""
    items.sort(key=lambda item: item.get_closest_marker('long') is None)
