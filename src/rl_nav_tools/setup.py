from glob import glob

from setuptools import find_packages, setup

package_name = 'rl_nav_tools'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml']),
                ('share/' + package_name + '/launch', glob('launch/*.launch.py'))],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rl_nav maintainers',
    maintainer_email='maintainers@rl-nav.dev',
    description='Episode recorder, relay, bag summaries, evaluation and the demo for rl_nav.',
    license='Apache-2.0',
    entry_points={'console_scripts': [
        'recorder_node = rl_nav_tools.recorder_node:main',
        'relay_node = rl_nav_tools.relay_node:main',
        'bag_summary = rl_nav_tools.bag_summary:main',
        'evaluate = rl_nav_tools.evaluate:main',
        'demo = rl_nav_tools.demo:main',
    ]},
)
