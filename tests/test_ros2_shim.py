"""The pip set-up's `ros2` (scripts/ros2_shim.py, on PATH after `source env.sh`) and the
README's commands as a newcomer types them: each verb against a real sim_node, the
executables on PATH, the gymnasium id without a prior import, and the shipped policy
driving with the policy file alone."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

from rosharness import wait_for

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()


def shell(command: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """command in bash after `source env.sh`, from the repository root, as a user runs it."""
    env = {k: v for k, v in os.environ.items() if k not in ('VIRTUAL_ENV',)}
    return subprocess.run(['bash', '-c', f'source env.sh && {command}'], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_env_sh_puts_ros2_and_the_executables_on_path():
    out = shell('command -v ros2 agent_node trainer_node sim_node report bag_summary '
                'evaluate fuzz')
    assert out.returncode == 0, out.stderr
    paths = out.stdout.split()
    assert paths[0].endswith('scripts/bin/ros2')
    assert all('/ros_ws/install/' in p for p in paths[1:]), paths


def test_ros2_run_finds_an_executable_through_the_ament_index():
    out = shell('ros2 run rl_nav_tools report --help')
    assert out.returncode == 0 and 'usage: report' in out.stdout, out.stderr
    missing = shell('ros2 run rl_nav_tools no_such_tool')
    assert missing.returncode != 0 and "no executable 'no_such_tool'" in missing.stderr


def test_ros2_launch_says_what_to_run_instead():
    out = shell('ros2 launch rl_nav_tools train.launch.py')
    assert out.returncode == 2 and 'make demo' in out.stderr and 'no PyPI wheel' in out.stderr


@pytest.mark.ros
def test_ros2_topic_list_echo_and_hz_against_a_simulator(ros_processes):
    ros_processes('rl_nav_sim', 'sim_node')
    listed = wait_for(lambda: (lambda o: o if '/scan' in o.stdout else None)(
        shell('ros2 topic list -t')), 60.0, interval=0.5, message='/scan listed')
    assert '/odom [nav_msgs/msg/Odometry]' in listed.stdout, listed.stdout
    echo = shell('ros2 topic echo /map --once', timeout=60)
    assert echo.returncode == 0, echo.stderr
    assert 'info:' in echo.stdout and 'resolution:' in echo.stdout and '---' in echo.stdout
    hz = shell('ros2 topic hz /goal_pose --window 1', timeout=60)
    assert hz.returncode == 0 and '/goal_pose:' in hz.stdout, hz.stderr


def test_ros2_bag_info_reads_a_recording(tmp_path):
    from rl_nav_tools.learning.demonstrations import expert_transitions, write_bag
    bag = tmp_path / 'demo_bag'
    n = write_bag(bag, list(expert_transitions(2, seed=1000)))
    out = shell(f'ros2 bag info {bag}')
    assert out.returncode == 0, out.stderr
    counts = [int(c) for c in re.findall(
        r'Topic: /demonstrations \| Type: rl_nav_msgs/msg/TransitionBatch \| Count: (\d+)',
        out.stdout)]
    total = int(re.search(r'Messages:\s+(\d+)', out.stdout).group(1))
    assert n > 0 and counts and sum(counts) == total > 0, out.stdout
    assert shell(f'ros2 bag info {tmp_path / "nothing"}').returncode != 0


def test_the_readme_gym_id_needs_no_prior_import():
    ids = re.findall(r"gym\.make\('([^']+)'\)", README)
    assert ids, 'README shows a gym.make call'
    for env_id in ids:
        code = f'import gymnasium as gym; env = gym.make({env_id!r}); print(env.observation_space)'
        out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                             timeout=120)
        assert out.returncode == 0, out.stderr[-2000:]


@pytest.mark.ros
def test_the_readme_policy_command_drives_and_reports_each_episode(ros_processes):
    """The README's shipped-policy lines as written (the simulator first, as it says), with
    a short budget appended: it drives (evaluate mode) and logs an outcome per episode."""
    assert 'source env.sh && sim_node' in README
    line = re.search(r'source env.sh && (agent_node --ros-args -p policy_file:=\S+)', README)
    assert line, 'README shows the shipped-policy command'
    ros_processes('rl_nav_sim', 'sim_node')
    out = shell(line.group(1) + ' -p episodes:=2', timeout=180)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    text = out.stdout + out.stderr
    assert 'evaluate: 1 robot(s)' in text and 'episode 1: ' in text and 'episode 2: ' in text


def test_the_shim_prints_messages_readably():
    sys.path.insert(0, str(ROOT / 'scripts'))
    import ros2_shim
    from geometry_msgs.msg import PoseStamped
    msg = PoseStamped()
    msg.header.frame_id = 'odom'
    msg.pose.position.x = 1.5
    text = ros2_shim.as_text(msg)
    assert "frame_id: 'odom'" in text and 'x: 1.5' in text
    assert ros2_shim.message_class('nav_msgs/msg/Odometry').__name__ == 'Odometry'
    with pytest.raises(ValueError):
        ros2_shim.message_class('Odometry')
