"""Test session set-up: DDS stays on loopback, on a domain of our own."""

import os
import random

# Must happen before anything initialises rclpy.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
if 'ROS_DOMAIN_ID' not in os.environ:
    os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
# pytest-xdist workers (gw0, gw1, ...) of one session each take a domain of their own, 50
# apart within 1..100: two tests at once must not see each other's trainers and agents
_worker = os.environ.get('PYTEST_XDIST_WORKER', '')
if _worker.startswith('gw') and _worker[2:].isdigit():
    os.environ['ROS_DOMAIN_ID'] = str(
        (int(os.environ['ROS_DOMAIN_ID']) - 1 + 50 * int(_worker[2:])) % 100 + 1)
os.environ.setdefault('PYTHONDONTWRITEBYTECODE', '1')

pytest_plugins = ['rosharness']
