"""Harness for topic-level tests: built executables as subprocesses, rclpy in the test.

- `RosProcess` starts the file `ros2 run <pkg> <exe>` would start
  (ros_ws/install/<pkg>/lib/<pkg>/<exe>), captures its output, stops it with SIGINT and
  reports its exit code.
- `RosProbe` is an rclpy node with its own Context, spun by an executor in a thread.
- `wait_for` polls a condition until a deadline (never a bare sleep as synchronisation).
"""

import os
import pathlib
import signal
import subprocess
import tempfile
import threading
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
INSTALL = ROOT / 'ros_ws' / 'install'


def executable(package: str, name: str) -> pathlib.Path:
    path = INSTALL / package / 'lib' / package / name
    if not path.exists():
        raise FileNotFoundError(f'{path} not built; run `make setup`')
    return path


def wait_for(condition, timeout: float, interval: float = 0.02, message=''):
    """Poll condition() until truthy or timeout seconds pass; return its last value.
    message: what was awaited, for the error; a callable is called at the timeout (to
    show what there was by then)."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            said = message() if callable(message) else message
            raise AssertionError(f'timed out after {timeout:.1f} s waiting for '
                                 f'{said or condition}')
        time.sleep(interval)


class RosProcess:
    """One node executable running as a child process."""

    def __init__(self, package: str, name: str, ros_args=(), args=(), env=None,
                 program=None):
        """program: run this argv instead of the package's executable (a test node)."""
        self.package, self.name = package, name
        cmd = [*(program or [str(executable(package, name))]), *args]
        if ros_args:
            cmd += ['--ros-args', *ros_args]
        self.cmd = cmd
        self._log = tempfile.TemporaryFile(mode='w+b')
        full_env = dict(os.environ)
        full_env.update(env or {})
        full_env['PYTHONUNBUFFERED'] = '1'
        full_env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
        self.proc = subprocess.Popen(cmd, stdout=self._log, stderr=subprocess.STDOUT,
                                     env=full_env, start_new_session=True)

    def output(self) -> str:
        self._log.flush()
        self._log.seek(0)
        return self._log.read().decode(errors='replace')

    def running(self) -> bool:
        return self.proc.poll() is None

    def stop(self, timeout: float = 15.0) -> int:
        """SIGINT, wait; SIGKILL if it does not exit in time. Returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
                raise AssertionError(f'{self.name} ignored SIGINT for {timeout} s:\n'
                                     + self.output())
        return self.proc.returncode

    def wait(self, timeout: float) -> int:
        return self.proc.wait(timeout)


class RosProbe:
    """An rclpy node in the test process, with its own Context and executor thread."""

    def __init__(self, name: str = 'test_probe'):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # context shut down while spinning
            pass

    def close(self):
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        self._rclpy.shutdown(context=self.context)
        self._thread.join(timeout=5.0)


@pytest.fixture
def ros_probe():
    probe = RosProbe()
    yield probe
    probe.close()


@pytest.fixture
def ros_processes():
    """Start processes with start(pkg, exe, ...); all are stopped (SIGINT) at teardown."""
    started = []

    def start(package, name, **kwargs):
        proc = RosProcess(package, name, **kwargs)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        proc.stop()
