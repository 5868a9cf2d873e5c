"""Train through the topics: a simulator + trainer_node + agent_node (ros2 launch
rl_nav_tools train.launch.py). The same three executables `make demo` starts with its own
launcher.

    ros2 launch rl_nav_tools train.launch.py algorithm:=td3 world:=maze run_dir:=runs/maze
    ros2 launch rl_nav_tools train.launch.py simulator:=kinematic_sim
    ros2 launch rl_nav_tools train.launch.py simulator:=none   # = rl_nav_agent learn.launch.py
    ros2 launch rl_nav_tools train.launch.py viz:=true   # + viz_node (Foxglove, port 8765)
    ros2 launch rl_nav_tools train.launch.py respawn:=true   # restart what dies, 1 s later

With respawn:=true a killed simulator, trainer or agent is started again (as `make chaos`
does): the trainer resumes from run_dir's checkpoint, the agent takes the latched policy.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def generate_launch_description():
    sim_share = get_package_share_directory('rl_nav_sim')
    share = get_package_share_directory('rl_nav_agent')
    trainer_config = os.path.join(share, 'config', 'trainer.yaml')
    agent_config = os.path.join(share, 'config', 'agent.yaml')
    arg = LaunchConfiguration
    supervised = {'respawn': arg('respawn'), 'respawn_delay': 1.0}
    return LaunchDescription([
        DeclareLaunchArgument('respawn', default_value='false',
                              description='start a simulator, trainer or agent that exits '
                              'again, 1 s later (see make chaos)'),
        DeclareLaunchArgument('algorithm', default_value='sac',
                              description='sac, td3, ddpg, ppo, a2c, reinforce, trpo or qprop'),
        DeclareLaunchArgument('world', default_value='random_obstacles'),
        DeclareLaunchArgument('run_dir', default_value='runs/launch',
                              description='checkpoint, metrics and curve folder'),
        DeclareLaunchArgument('simulator', default_value='sim_node',
                              description='sim_node, kinematic_sim, or none (bring your own '
                              'simulator or robot; see docs/CONTRACT.md)'),
        *[Node(package='rl_nav_sim', executable=exe, name='sim', output='screen',
               parameters=[os.path.join(sim_share, 'config', config), {'world': arg('world')}],
               **supervised,
               condition=IfCondition(PythonExpression(
                   ["'", arg('simulator'), f"' == '{exe}'"])))
          for exe, config in (('sim_node', 'sim.yaml'), ('kinematic_sim', 'kinematic_sim.yaml'))],
        Node(package='rl_nav_agent', executable='trainer_node', name='trainer',
             output='screen', parameters=[trainer_config, {'algorithm': arg('algorithm'),
                                                           'run_dir': arg('run_dir'),
                                                           'use_sim_time': True}],
             **supervised),
        Node(package='rl_nav_agent', executable='agent_node', name='agent', output='screen',
             parameters=[agent_config, {'use_sim_time': True}], **supervised),
        DeclareLaunchArgument('viz', default_value='false',
                              description='also start viz_node: a live Foxglove view on '
                              'ws://localhost:8765'),
        Node(package='rl_nav_tools', executable='viz_node', name='viz', output='screen',
             condition=IfCondition(arg('viz'))),
    ])
