from glob import glob

from setuptools import find_packages, setup

package_name = 'rl_nav_agent'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rl_nav maintainers',
    maintainer_email='maintainers@rl-nav.dev',
    description='Online deep-RL navigation agent and trainer for rl_nav.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'agent_node = rl_nav_agent.nodes.agent_node:main',
            'trainer_node = rl_nav_agent.nodes.trainer_node:main',
        ],
    },
)
