"""rl_nav_common: metadata in setup.cfg; here what is installed besides the package."""

from setuptools import setup

package_name = 'rl_nav_common'

setup(
    data_files=[('share/ament_index/resource_index/packages', ['resource/' + package_name]),
                ('share/' + package_name, ['package.xml'])],
)
