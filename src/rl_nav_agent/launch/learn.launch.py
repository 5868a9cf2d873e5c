"""Learn on your own simulator or robot: trainer_node + agent_node with the defaults of
config/*.yaml (ros2 launch rl_nav_agent learn.launch.py). The simulator (or robot driver)
must offer the topics of docs/CONTRACT.md; rl_nav_tools' train.launch.py also starts one
of rl_nav_sim's.

    ros2 launch rl_nav_agent learn.launch.py algorithm:=td3 run_dir:=runs/robot
    ros2 launch rl_nav_agent learn.launch.py use_sim_time:=false   # a real robot
    ros2 launch rl_nav_agent learn.launch.py respawn:=true   # restart what exits, 1 s later
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    config = os.path.join(get_package_share_directory('rl_nav_agent'), 'config')
    arg = LaunchConfiguration
    sim_time = ParameterValue(arg('use_sim_time'), value_type=bool)
    supervised = {'respawn': arg('respawn'), 'respawn_delay': 1.0}
    return LaunchDescription([
        DeclareLaunchArgument('respawn', default_value='false',
                              description='start the trainer or the agent again when it '
                              'exits, 1 s later (see make chaos)'),
        DeclareLaunchArgument('algorithm', default_value='sac',
                              description='sac, td3, ddpg, ppo, a2c, reinforce, trpo or qprop'),
        DeclareLaunchArgument('run_dir', default_value='runs/launch',
                              description='checkpoint, metrics and curve folder'),
        DeclareLaunchArgument('use_sim_time', default_value='true',
                              description='follow /clock (false on a real robot)'),
        Node(package='rl_nav_agent', executable='trainer_node', name='trainer',
             output='screen', parameters=[os.path.join(config, 'trainer.yaml'), {
                 'algorithm': arg('algorithm'), 'run_dir': arg('run_dir'),
                 'use_sim_time': sim_time}], **supervised),
        Node(package='rl_nav_agent', executable='agent_node', name='agent', output='screen',
             parameters=[os.path.join(config, 'agent.yaml'), {'use_sim_time': sim_time}],
             **supervised),
    ])
