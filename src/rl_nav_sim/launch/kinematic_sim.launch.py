"""Start kinematic_sim with the defaults of config/kinematic_sim.yaml
(ros2 launch rl_nav_sim kinematic_sim.launch.py world:=maze publish_contact:=true).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    config = os.path.join(get_package_share_directory('rl_nav_sim'), 'config',
                          'kinematic_sim.yaml')
    args = {
        'world': ('random_obstacles', 'built-in world name or YAML path', str),
        'mode': ('lockstep', 'lockstep or realtime', str),
        'seed': ('0', 'simulator seed', int),
        'publish_contact': ('false', 'also publish the optional contact topic', bool),
        'sensor_qos': ('reliable', 'reliable or best_effort scan/odom', str),
    }
    overrides = {name: ParameterValue(LaunchConfiguration(name), value_type=kind)
                 for name, (_, _, kind) in args.items()}
    return LaunchDescription([
        *[DeclareLaunchArgument(name, default_value=default, description=desc)
          for name, (default, desc, _) in args.items()],
        DeclareLaunchArgument('namespace', default_value='', description='robot namespace'),
        Node(package='rl_nav_sim', executable='kinematic_sim', name='kinematic_sim',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[config, overrides]),
    ])
