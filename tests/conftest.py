"""Test session set-up: DDS stays on loopback, on a domain of our own."""

import os
import random

# Must happen before anything initialises rclpy.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
if 'ROS_DOMAIN_ID' not in os.environ:
    os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
os.environ.setdefault('PYTHONDONTWRITEBYTECODE', '1')

pytest_plugins = ['rosharness']
