"""rl_nav_agent installs on a robot without the simulator: every one of its modules imports
with rl_nav_sim, pymunk and gymnasium made unimportable; rl_nav_common needs no torch (numpy
only for grid_paths, the path search the simulators' expert and the agent's planner share)."""

import subprocess
import sys
import textwrap

import pytest

BLOCKER = textwrap.dedent('''
    import importlib, importlib.abc, pkgutil, sys

    class Block(importlib.abc.MetaPathFinder):
        def __init__(self, names):
            self.names = names
        def find_spec(self, name, path=None, target=None):
            if name.split('.')[0] in self.names:
                raise ImportError(f'{name} is blocked in this test')
            return None

    blocked = set(sys.argv[2].split(','))
    for name in list(sys.modules):
        if name.split('.')[0] in blocked:
            del sys.modules[name]
    sys.meta_path.insert(0, Block(blocked))
    package = importlib.import_module(sys.argv[1])
    names = [m.name for m in pkgutil.walk_packages(package.__path__, sys.argv[1] + '.')]
    for name in names:
        importlib.import_module(name)
    print(len(names), 'modules imported')
''')


@pytest.mark.parametrize('package,blocked', [
    ('rl_nav_agent', 'rl_nav_sim,rl_nav_tools,rl_nav_harness,pymunk,gymnasium'),
    ('rl_nav_tools', 'rl_nav_harness,websockets'),
    ('rl_nav_common', 'rl_nav_sim,rl_nav_agent,rl_nav_tools,torch,pymunk,gymnasium'),
])
def test_package_imports_without(package, blocked):
    result = subprocess.run([sys.executable, '-c', BLOCKER, package, blocked],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    assert int(result.stdout.split()[0]) >= (20 if package == 'rl_nav_agent' else 5)


def test_the_blocker_blocks():
    """The same check fails for a package that does import a blocked one."""
    result = subprocess.run([sys.executable, '-c', BLOCKER, 'rl_nav_tools', 'rl_nav_sim'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode != 0 and 'rl_nav_sim' in result.stderr
