"""Which simulator the conformance suite runs against, and the client it talks through.

    make conformance SIM="<command that starts a simulator>" [SIM_NS=robot_0]
                     [SIM_REQUIRE=reset,goal_pose,contact,clock] [SIM_SYNC=latest]

sets RL_NAV_CONFORMANCE_SIM / _NS / _REQUIRE / _SYNC. SIM_SYNC=latest checks a simulator
for agent_node's sync:=latest (scan and odometry stamps may differ by up to 0.1 s)
instead of the default one stamp per step. Without a command the suite runs against
both simulators of this project (that is what `make test` does), each required to offer
every optional part. An optional part a simulator does not offer is skipped, with the
reason, unless it is listed in RL_NAV_CONFORMANCE_REQUIRE (then its absence fails).
"""

import os
import shlex
import signal
import subprocess
import tempfile

import pytest
from contract_client import ContractClient
from rosharness import RosProbe, executable

OPTIONAL = ('reset', 'goal_pose', 'contact', 'clock')


def _builtin():
    fast = ['-p', 'lockstep_timeout:=0.1']       # steps without commands come quicker
    return [
        ('sim_node', [str(executable('rl_nav_sim', 'sim_node')), '--ros-args', *fast],
         set(OPTIONAL)),
        # and the other cmd_vel type the contract allows: the suite checks both
        ('kinematic_sim', [str(executable('rl_nav_sim', 'kinematic_sim')), '--ros-args',
                           *fast, '-p', 'publish_contact:=true',
                           '-p', 'cmd_vel_type:=twist_stamped'], set(OPTIONAL)),
    ]


def _targets():
    command = os.environ.get('RL_NAV_CONFORMANCE_SIM', '').strip()
    if not command:
        return _builtin()
    required = {p.strip() for p in os.environ.get('RL_NAV_CONFORMANCE_REQUIRE', '').split(',')
                if p.strip()}
    unknown = required - set(OPTIONAL)
    if unknown:
        raise pytest.UsageError(f'RL_NAV_CONFORMANCE_REQUIRE: unknown part(s) {sorted(unknown)}'
                                f'; the optional parts are {list(OPTIONAL)}')
    return [('custom', ['bash', '-c', 'exec ' + command], required)]


class SimulatorUnderTest:
    def __init__(self, name, argv, required):
        self.name, self.argv, self.required = name, argv, required
        self.ns = os.environ.get('RL_NAV_CONFORMANCE_NS', '').strip().strip('/')
        self.sync = os.environ.get('RL_NAV_CONFORMANCE_SYNC', '').strip() or 'stamp'
        if self.sync not in ('stamp', 'latest'):
            raise pytest.UsageError(f"RL_NAV_CONFORMANCE_SYNC: {self.sync!r} is not 'stamp' "
                                    "or 'latest'")
        self._log = tempfile.TemporaryFile(mode='w+b')
        env = dict(os.environ, PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0')
        self.proc = subprocess.Popen(argv, stdout=self._log, stderr=subprocess.STDOUT,
                                     env=env, start_new_session=True)

    def output(self) -> str:
        self._log.flush()
        self._log.seek(0)
        return self._log.read().decode(errors='replace')[-4000:]

    def running(self) -> bool:
        return self.proc.poll() is None

    def interrupt(self, timeout: float = 10.0):
        """SIGINT to the process group (`ros2 run` has a child); the exit code, or None
        if it had to be killed."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
                return None
        return self.proc.returncode


TARGETS = None


def pytest_generate_tests(metafunc):
    global TARGETS
    if 'target' in metafunc.fixturenames:
        TARGETS = TARGETS or _targets()
        metafunc.parametrize('target', TARGETS, ids=[t[0] for t in TARGETS], scope='module',
                             indirect=True)


@pytest.fixture(scope='module')
def target(request):
    return request.param


@pytest.fixture(scope='module')
def simulator(target):
    name, argv, required = target
    sim = SimulatorUnderTest(name, argv, required)
    yield sim
    sim.interrupt()


@pytest.fixture(scope='module')
def probe(simulator):
    p = RosProbe('conformance_probe')
    yield p
    p.close()


@pytest.fixture(scope='module')
def client(simulator, probe):
    try:
        c = ContractClient(probe, simulator.ns, sync=simulator.sync)
    except AssertionError as exc:
        raise AssertionError(f'{exc}\n--- simulator output ({shlex.join(simulator.argv)}) '
                             f'---\n{simulator.output()}') from None
    yield c
    c.stop()


@pytest.fixture
def sim(simulator, client):
    """The client, with the simulator checked to be alive before and after the test."""
    assert simulator.running(), f'the simulator exited:\n{simulator.output()}'
    client.stop()
    yield client
    client.stop()
    assert simulator.running(), f'the simulator exited during the test:\n{simulator.output()}'


def needs(simulator, client, part: str):
    """Skip (or fail, when required) a check of an optional part the simulator lacks."""
    offered = client.offers(part)
    if offered:
        return
    if part in simulator.required:
        pytest.fail(f'{simulator.name} must offer the optional part "{part}" (required here) '
                    f'but does not: {client.why_not(part)}')
    pytest.skip(f'optional part "{part}" not offered: {client.why_not(part)}')
