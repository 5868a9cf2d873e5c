"""Start sim_node with the defaults of config/sim.yaml (ros2 launch rl_nav_sim sim.launch.py).

    ros2 launch rl_nav_sim sim.launch.py world:=maze n_robots:=4 mode:=realtime
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    config = os.path.join(get_package_share_directory('rl_nav_sim'), 'config', 'sim.yaml')
    args = {
        'world': ('random_obstacles', 'built-in world name or YAML path', str),
        'n_robots': ('1', 'robots to simulate', int),
        'mode': ('lockstep', 'lockstep or realtime', str),
        'real_time_factor': ('1.0', 'sim s per wall s in realtime mode', float),
        'seed': ('0', 'simulator seed', int),
    }
    overrides = {name: ParameterValue(LaunchConfiguration(name), value_type=kind)
                 for name, (_, _, kind) in args.items()}
    return LaunchDescription([
        *[DeclareLaunchArgument(name, default_value=default, description=desc)
          for name, (default, desc, _) in args.items()],
        DeclareLaunchArgument('namespace', default_value='', description='node namespace'),
        Node(package='rl_nav_sim', executable='sim_node', name='sim',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[config, overrides]),
    ])
