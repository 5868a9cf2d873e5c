"""Drive to goals with a trained policy along a global plan: planner_node (map + goal_pose
-> plan) and agent_node (plan -> cmd_vel) with the defaults of config/*.yaml
(ros2 launch rl_nav_agent navigate.launch.py). The robot or simulator offers the topics of
docs/CONTRACT.md and a map (nav_msgs/OccupancyGrid on map, e.g. the simulators'
publish_map or a map server), or with map_source:=scans none (plans on what the robot's
scans have shown); goals come on goal_pose (docs/DEPLOY.md).

    ros2 launch rl_nav_agent navigate.launch.py policy_file:=policies/sac_random_obstacles.npz
    ros2 launch rl_nav_agent navigate.launch.py use_sim_time:=false   # a real robot
    ros2 launch rl_nav_agent navigate.launch.py policy_file:=... map_source:=scans   # no map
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
    return LaunchDescription([
        DeclareLaunchArgument('policy_file', description='the trained policy (.npz)'),
        DeclareLaunchArgument('use_sim_time', default_value='true',
                              description='follow /clock (false on a real robot)'),
        DeclareLaunchArgument('plan_lookahead', default_value='1.5',
                              description='m along the plan the policy steers for'),
        DeclareLaunchArgument('map_source', default_value='map',
                              description="plans on the map topic ('map') or on the "
                              "robot's own scans ('scans')"),
        Node(package='rl_nav_agent', executable='planner_node', name='planner',
             output='screen', parameters=[os.path.join(config, 'planner.yaml'), {
                 'use_sim_time': sim_time, 'map_source': arg('map_source')}]),
        Node(package='rl_nav_agent', executable='agent_node', name='agent', output='screen',
             parameters=[os.path.join(config, 'agent.yaml'), {
                 'policy_file': arg('policy_file'), 'use_sim_time': sim_time,
                 'use_reset': False, 'goal_source': 'topic',
                 'plan_lookahead': ParameterValue(arg('plan_lookahead'), value_type=float)}]),
    ])
