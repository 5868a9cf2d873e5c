"""rl_nav_harness: metadata in setup.cfg; here what is installed besides the package."""

from setuptools import setup

package_name = 'rl_nav_harness'

setup(
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml'])],
    entry_points={'console_scripts': [
        'fuzz = rl_nav_harness.fuzz.harness:main',
        'soak = rl_nav_harness.soak:main',
        'chaos = rl_nav_harness.chaos:main',
        'topic_probe = rl_nav_harness.topic_probe:main',
        'multihost = rl_nav_harness.multihost:main',
        'actor_host = rl_nav_harness.actor_host:main',
    ]},
)
