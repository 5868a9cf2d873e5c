"""The QoS profiles of rl_nav's topics (REP-2003; the topic tables in docs/)."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

# scan, odom, contact, /clock, /tf as published by our simulators: reliable, shallow.
SENSOR = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# goal_pose, policy_weights, /tf_static: the last message reaches late joiners.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# transitions, episode results, statistics: reliable with a deep queue (sequence numbers
# count what is lost anyway).
STREAM = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# cmd_vel into a simulator: only the newest command matters.
COMMAND = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
# plan into the agent: the newest global plan; volatile, so that planners publishing it
# volatile or transient local (planner_node: LATCHED) both match.
PLAN = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)


def sensor_qos(name: str) -> QoSProfile:
    """'reliable' (SENSOR) or 'best_effort' (ROS sensor-data QoS, as drivers publish)."""
    if name == 'reliable':
        return SENSOR
    if name == 'best_effort':
        return qos_profile_sensor_data
    raise ValueError(f"sensor QoS {name!r} is not 'reliable' or 'best_effort'")
