from glob import glob

from setuptools import find_packages, setup

package_name = 'rl_nav_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/worlds', glob('worlds/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rl_nav maintainers',
    maintainer_email='maintainers@rl-nav.dev',
    description='Fast 2D simulators (pymunk and kinematic) of differential-drive robots with '
                'lidar for rl_nav.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = rl_nav_sim.nodes.sim_node:main',
            'kinematic_sim = rl_nav_sim.nodes.kinematic_node:main',
        ],
    },
)
