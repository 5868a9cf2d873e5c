"""viz_node: a live Foxglove view over a local WebSocket. A real simulator and agent run
(the shipped policy, no trainer); a WebSocket client speaking Foxglove's protocol checks
the advertised channels and decodes what it receives with the advertised schemas."""

import json
import pathlib
import socket

import pytest
from foxglove_client import FoxgloveClient
from rosharness import wait_for
from sensor_msgs.msg import LaserScan

from rl_nav_common.episodes import eval_seeds

pytestmark = pytest.mark.ros
ROOT = pathlib.Path(__file__).resolve().parents[1]
POLICY = ROOT / 'policies' / 'sac_random_obstacles.npz'
TOPICS = ['/scene', '/tf', '/robot/scan', '/robot/map', '/episodes', '/episode_stats']


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def test_viz_node_serves_the_scene_scans_room_and_outcomes(ros_processes, ros_probe):
    port = free_port()
    viz = ros_processes('rl_nav_tools', 'viz_node', ros_args=[
        '-p', f'port:={port}', '-p', 'publish_rate:=20.0', '-p', 'map_period:=0.5'])
    ros_processes('rl_nav_sim', 'sim_node')
    wait_for(lambda: f'ws://127.0.0.1:{port}' in viz.output(), 30.0,
             message='viz_node serving')
    client = FoxgloveClient(f'ws://127.0.0.1:{port}')
    try:
        channels = client.wait_for_topics(TOPICS)
        assert client.server_info['name'] == 'rl_nav viz_node'
        assert channels['/scene']['schemaName'] == 'foxglove.SceneUpdate'
        assert channels['/robot/scan']['schemaName'] == 'foxglove.LaserScan'
        assert channels['/robot/map']['schemaName'] == 'foxglove.Grid'
        assert channels['/episodes']['schemaName'] == 'foxglove.Log'
        assert channels['/episode_stats']['encoding'] == 'json'
        client.subscribe(channels.values())
        # more episodes than are checked: the first ones can end before DDS has matched the
        # new agent's publisher with viz_node's subscription (volatile: those are not seen)
        seeds = eval_seeds(8)
        agent = ros_processes('rl_nav_agent', 'agent_node', ros_args=[
            '-p', f'policy_file:={POLICY}', '-p', 'mode:=evaluate', '-p', 'episodes:=8',
            '-p', f"episode_seeds:=[{','.join(map(str, seeds))}]"])
        seen = {}
        for topic, _, msg in client.messages(60.0):
            seen.setdefault(topic, []).append(msg)
            if len(seen) == len(TOPICS) and seen['/episode_stats'][-1]['episodes'] >= 2:
                break
    finally:
        client.close()
    assert set(seen) == set(TOPICS), (sorted(seen), agent.output()[-2000:],
                                      viz.output()[-2000:])
    ids = {e.id for update in seen['/scene'] for e in update.entities}
    assert {'robot/robot', 'goal/robot', 'path/robot'} <= ids
    robot = next(e for update in seen['/scene'] for e in update.entities
                 if e.id == 'robot/robot')
    assert robot.frame_id == 'odom' and robot.cylinders[0].size.x == pytest.approx(0.36)
    paths = [e for update in seen['/scene'] for e in update.entities if e.id == 'path/robot']
    assert max(len(p.lines[0].points) for p in paths) > 5          # the robot moved
    scan = seen['/robot/scan'][-1]
    assert len(scan.ranges) == 360 and scan.frame_id == 'odom'     # sim_node's lidar
    assert scan.end_angle > scan.start_angle
    grid = seen['/robot/map'][-1]
    rows = len(grid.data) // grid.column_count
    assert grid.cell_size.x == pytest.approx(0.05) and rows * grid.column_count == \
        len(grid.data) and rows > 100
    assert grid.fields[0].name == 'occupancy' and max(grid.data) == 100 and min(grid.data) == 0
    transforms = seen['/tf'][-1].transforms
    assert [(t.parent_frame_id, t.child_frame_id) for t in transforms] == [('world', 'odom')]
    logs = [m.message for m in seen['/episodes']]
    assert all('evaluation episode' in text for text in logs)
    assert all(any(o in text for o in ('goal', 'collision', 'timeout')) for text in logs)
    stats = seen['/episode_stats'][-1]
    assert stats['episodes'] >= 2 and 0.0 <= stats['success_rate'] <= 1.0

    bad = LaserScan()                  # hostile input: logged and skipped, the node lives
    bad.header.frame_id = 'laser'
    bad.angle_increment = float('nan')
    bad.ranges = [1.0] * 10
    pub = ros_probe.node.create_publisher(LaserScan, 'scan', 10)
    wait_for(lambda: pub.get_subscription_count() >= 1, 10.0)
    # viz_node reads scans best-effort with a shallow queue beside the simulator's: send
    # the bad one until it is seen (one of three could be overwritten on a loaded machine)
    wait_for(lambda: pub.publish(bad) or 'robot scan skipped' in viz.output(), 20.0,
             interval=0.05, message='skip logged')
    assert viz.running()
    assert json.dumps(stats)   # plain JSON values
