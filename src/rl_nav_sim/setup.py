"""rl_nav_sim: metadata in setup.cfg; here what is installed besides the package."""

from glob import glob

from setuptools import setup

package_name = 'rl_nav_sim'

setup(
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml']),
                ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
                ('share/' + package_name + '/config', glob('config/*.yaml')),
                ('share/' + package_name + '/worlds', glob('worlds/*.yaml'))],
    entry_points={'console_scripts': [
        'sim_node = rl_nav_sim.nodes.sim_node:main',
        'kinematic_sim = rl_nav_sim.nodes.kinematic_node:main',
    ]},
)
