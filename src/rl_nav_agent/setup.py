"""rl_nav_agent: metadata in setup.cfg; here what is installed besides the package."""

from glob import glob

from setuptools import setup

package_name = 'rl_nav_agent'

setup(
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml']),
                ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
                ('share/' + package_name + '/config', glob('config/*.yaml'))],
    entry_points={'console_scripts': [
        'agent_node = rl_nav_agent.nodes.agent_node:main',
        'trainer_node = rl_nav_agent.nodes.trainer_node:main',
        'planner_node = rl_nav_agent.nodes.planner_node:main',
    ]},
)
