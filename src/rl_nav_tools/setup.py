"""rl_nav_tools: metadata in setup.cfg; here what is installed besides the package."""

from glob import glob

from setuptools import setup

package_name = 'rl_nav_tools'

setup(
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml']),
                ('share/' + package_name + '/launch', glob('launch/*.launch.py'))],
    entry_points={'console_scripts': [
        'recorder_node = rl_nav_tools.recorder_node:main',
        'relay_node = rl_nav_tools.relay_node:main',
        'bag_summary = rl_nav_tools.bag_summary:main',
        'evaluate = rl_nav_tools.evaluate:main',
        'demo = rl_nav_tools.demo:main',
        'demonstrations = rl_nav_tools.demonstrations:main',
        'export_policy = rl_nav_tools.export_policy:main',
        'report = rl_nav_tools.report:main',
        'viz_node = rl_nav_tools.viz_node:main',
        'fuzz = rl_nav_tools.fuzz.harness:main',
        'soak = rl_nav_tools.soak:main',
        'chaos = rl_nav_tools.chaos:main',
        'study = rl_nav_tools.study.cli:main',
        'topic_probe = rl_nav_tools.topic_probe:main',
        'multihost = rl_nav_tools.multihost:main',
        'actor_host = rl_nav_tools.actor_host:main',
    ]},
)
