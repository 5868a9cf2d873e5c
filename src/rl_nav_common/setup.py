from setuptools import find_packages, setup

package_name = 'rl_nav_common'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='rl_nav maintainers',
    maintainer_email='maintainers@rl-nav.dev',
    description='Node plumbing shared by every rl_nav node: main, parameter tables, QoS.',
    license='Apache-2.0',
)
