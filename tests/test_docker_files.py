"""docker/ cannot be built here (no Docker engine): check what can be checked without it,
so that a renamed executable or a pip-installed ROS package cannot slip in unnoticed."""

import pathlib
import re

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]


def console_scripts(package: str) -> set:
    text = (ROOT / 'src' / package / 'setup.py').read_text()
    return set(re.findall(r"'(\w+) = " + package + r"\.[\w.]+:main'", text))


def test_dockerfile_builds_with_colcon_on_the_official_image_without_ros_wheels():
    text = (ROOT / 'docker' / 'Dockerfile').read_text()
    assert re.search(r'^FROM ros:jazzy\b', text, re.M)
    assert 'colcon build' in text and 'rosdep install --from-paths' in text
    for copied in re.findall(r'^COPY (\S+)', text, re.M):
        assert (ROOT / copied).exists(), f'COPY {copied}: no such path'
    pins = (ROOT / 'requirements-ros-apt.txt').read_text()
    ros_wheels = [line for line in pins.splitlines()
                  if re.match(r'(rclpy|rosidl|rcl|ament|rmw|ros2|rosbag2)', line)]
    assert ros_wheels == [], 'ROS comes from apt in the image, not from pip'
    assert 'torch==2.13.0' in pins


def test_compose_runs_sim_trainer_and_agent_from_real_executables():
    compose = yaml.safe_load((ROOT / 'docker' / 'compose.yaml').read_text())
    services = compose['services']
    assert set(services) == {'sim', 'trainer', 'agent', 'viz'}
    scripts = {p: console_scripts(p) for p in ('rl_nav_sim', 'rl_nav_agent', 'rl_nav_tools')}
    for name, service in services.items():
        cmd = service['command']
        assert cmd[:2] == ['ros2', 'run'], cmd
        exe = re.sub(r'\$\{RL_NAV_SIM:-(\w+)\}', r'\1', cmd[3])
        assert exe in scripts[cmd[2]], f'{name}: {cmd[2]} has no executable {exe}'
        env = service['environment']
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'].endswith(':-LOCALHOST}')
        assert service['network_mode'] == 'host'
        assert service['restart'] == 'unless-stopped'     # what make chaos recovers from
    assert 'kinematic_sim' in scripts['rl_nav_sim']


def test_multihost_compose_runs_one_learner_and_actor_replicas():
    compose = yaml.safe_load((ROOT / 'docker' / 'compose.multihost.yaml').read_text())
    services = compose['services']
    assert set(services) == {'learner', 'actor'}
    packages = ('rl_nav_sim', 'rl_nav_agent', 'rl_nav_tools', 'rl_nav_harness')
    scripts = {p: console_scripts(p) for p in packages}
    for service in services.values():
        cmd = service['command']
        assert cmd[:2] == ['ros2', 'run'] and cmd[3] in scripts[cmd[2]], cmd
        env = service['environment']
        assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'].endswith(':-SUBNET}')
        assert 'ROS_DOMAIN_ID' in env and 'ROS_STATIC_PEERS' in env
        assert service['networks'] == ['rl_nav'] and 'network_mode' not in service
    assert services['learner']['command'][2:4] == ['rl_nav_agent', 'trainer_node']
    assert 'use_sim_time:=false' in services['learner']['command']   # no clock needed
    assert services['actor']['command'][2:4] == ['rl_nav_harness', 'actor_host']
    assert services['actor']['deploy']['replicas'] >= 2
