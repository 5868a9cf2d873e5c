"""rl_nav_tools: metadata in setup.cfg; here what is installed besides the package."""

from glob import glob

from setuptools import setup

package_name = 'rl_nav_tools'

setup(
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml']),
                ('share/' + package_name + '/launch', glob('launch/*.launch.py'))],
    entry_points={'console_scripts': [
        'recorder_node = rl_nav_tools.nodes.recorder_node:main',
        'relay_node = rl_nav_tools.nodes.relay_node:main',
        'bag_summary = rl_nav_tools.run.bag_summary:main',
        'evaluate = rl_nav_tools.run.evaluate:main',
        'demo = rl_nav_tools.run.demo:main',
        'demonstrations = rl_nav_tools.learning.demonstrations:main',
        'export_policy = rl_nav_tools.run.export_policy:main',
        'report = rl_nav_tools.run.report:main',
        'robustness = rl_nav_tools.run.robustness:main',
        'viz_node = rl_nav_tools.nodes.viz_node:main',
        'study = rl_nav_tools.learning.study.cli:main',
    ]},
)
