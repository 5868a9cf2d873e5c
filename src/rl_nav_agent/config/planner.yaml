# planner_node's defaults (rl_nav_agent/nodes/planner_node.py's PARAMS; docs/PARAMETERS.md)
/**:
  ros__parameters:
    robot_radius: 0.18
    resolution: 0.1
    replan_period: 1.0
    map_source: map
    warn_period: 5.0
