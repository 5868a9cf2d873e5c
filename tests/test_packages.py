"""Package manifests: valid, and declaring every ROS package the code imports."""

import ast
import os
import pathlib

import pytest
import yaml
from catkin_pkg.package import parse_package

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = sorted(p.parent for p in (ROOT / 'src').glob('*/package.xml'))
PYTHON_PACKAGES = [p for p in PACKAGES if (p / 'setup.py').exists()]

# Keys of the upstream rosdistro database (rosdep/python.yaml) that we use.
UPSTREAM_ROSDEP_KEYS = {'python3-numpy', 'python3-yaml', 'python3-pil', 'python3-pytest',
                        'python3-matplotlib', 'python3-flake8'}
OWN_ROSDEP_KEYS = set(yaml.safe_load((ROOT / 'rosdep' / 'rl_nav.yaml').read_text()))


# ROS packages of every real install that the PyPI wheels do not provide.
NOT_IN_WHEELS = {'tf2_msgs', 'launch', 'launch_ros'}


def installed_ros_packages():
    names = set()
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        index = pathlib.Path(prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages'
        if index.is_dir():
            names.update(p.name for p in index.iterdir())
    return names


def is_ros_package(module: str, known: set) -> bool:
    return (module in known or module in NOT_IN_WHEELS
            or module.endswith(('_msgs', '_srvs', '_interfaces')))


def imported_top_level_modules(package_dir: pathlib.Path):
    modules = {}
    for path in sorted(package_dir.rglob('*.py')):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                modules.setdefault(name.split('.')[0], path.relative_to(ROOT))
    return modules


def declared(package_dir):
    pkg = parse_package(str(package_dir / 'package.xml'))
    deps = (pkg.build_depends + pkg.exec_depends + pkg.build_export_depends
            + pkg.test_depends + pkg.buildtool_depends)
    return pkg, {d.name for d in deps}


def test_all_packages_exist():
    assert {p.name for p in PACKAGES} == {'rl_nav_msgs', 'rl_nav_common', 'rl_nav_sim',
                                          'rl_nav_agent', 'rl_nav_tools', 'rl_nav_harness'}


@pytest.mark.parametrize('package_dir', PACKAGES, ids=lambda p: p.name)
def test_manifest_is_valid_format_3(package_dir):
    pkg, _ = declared(package_dir)  # parse_package validates strictly (catkin_pkg)
    assert pkg.package_format == 3
    assert pkg.name == package_dir.name


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=lambda p: p.name)
def test_manifest_declares_every_ros_import(package_dir):
    known = installed_ros_packages()
    assert 'rclpy' in known, 'AMENT_PREFIX_PATH does not reach the ROS install (source env.sh)'
    _, deps = declared(package_dir)
    missing = {module: str(where)
               for module, where in imported_top_level_modules(package_dir).items()
               if is_ros_package(module, known) and module != package_dir.name
               and module not in deps}
    assert not missing, f'{package_dir.name}/package.xml lacks <exec_depend> for {missing}'


@pytest.mark.parametrize('package_dir', PACKAGES, ids=lambda p: p.name)
def test_every_dependency_is_a_ros_package_or_a_rosdep_key(package_dir):
    known = installed_ros_packages() | {p.name for p in PACKAGES} | NOT_IN_WHEELS
    _, deps = declared(package_dir)
    unknown = sorted(d for d in deps if d not in known and d not in UPSTREAM_ROSDEP_KEYS
                     and d not in OWN_ROSDEP_KEYS)
    assert not unknown, f'no rosdep key for {unknown}: add them to rosdep/rl_nav.yaml'


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=lambda p: p.name)
def test_ament_python_layout(package_dir):
    name = package_dir.name
    assert (package_dir / 'resource' / name).exists()
    cfg = (package_dir / 'setup.cfg').read_text()
    assert f'script_dir=$base/lib/{name}' in cfg
    assert f'install_scripts=$base/lib/{name}' in cfg


# rosdep key of each third-party Python module the packages import (exec_depend)
PYTHON_KEYS = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'PIL': 'python3-pil',
               'matplotlib': 'python3-matplotlib', 'torch': 'python3-torch-pip',
               'gymnasium': 'python3-gymnasium-pip', 'foxglove': 'python3-foxglove-sdk-pip',
               'rosbags': 'python3-rosbags-pip', 'websockets': 'python3-websockets-pip',
               'optuna': 'python3-optuna-pip', 'pymunk': 'python3-pymunk-pip',
               'tensorboard': 'python3-tensorboard-pip', 'onnx': 'python3-onnx-pip',
               'gymnasium_robotics': 'python3-gymnasium-robotics-pip'}


def runtime_modules(package_dir):
    """Top-level modules imported by the package's installed code (not its test/)."""
    code = package_dir / package_dir.name
    return set(imported_top_level_modules(code))


@pytest.mark.parametrize('package_dir', PYTHON_PACKAGES, ids=lambda p: p.name)
def test_python_run_time_dependencies_are_declared_exactly(package_dir):
    """Each third-party module the package's code imports has its exec_depend, and each
    python3-* exec_depend is imported by that code: a robot install pulls in what the
    package runs, no more."""
    pkg = parse_package(str(package_dir / 'package.xml'))
    declared_keys = {d.name for d in pkg.exec_depends if d.name.startswith('python3-')}
    imported = runtime_modules(package_dir)
    needed = {PYTHON_KEYS[m] for m in imported if m in PYTHON_KEYS}
    assert needed - declared_keys == set(), \
        f'{package_dir.name}: undeclared {needed - declared_keys}'
    assert declared_keys - needed == set(), \
        f'{package_dir.name}: declared but never imported {declared_keys - needed}'
