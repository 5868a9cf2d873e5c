"""A small process launcher for the pip environment (which has no `ros2 launch`).

Starts the same executables `ros2 run` would (ros_ws/install/<pkg>/lib/<pkg>/<exe>, found
through AMENT_PREFIX_PATH), each in its own process group with its output in a log file;
forwards SIGINT/SIGTERM to all of them; stops them with SIGINT, then SIGTERM, then SIGKILL.
"""

from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import time


def find_executable(package: str, name: str) -> pathlib.Path:
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = pathlib.Path(prefix) / 'lib' / package / name
        if path.exists():
            return path
    raise FileNotFoundError(f"no executable '{name}' of package '{package}' on "
                            'AMENT_PREFIX_PATH (build the workspace and source env.sh)')


class Launcher:
    def __init__(self, log_dir):
        self.log_dir = pathlib.Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs = {}

    def start(self, name: str, package: str, executable: str, ros_args=(), args=(),
              env=None, nice: int = 0, prefix=()) -> subprocess.Popen:
        """prefix: a command the executable runs under (e.g. netns.Topology.prefix(host),
        which execs it inside another network namespace: the pid is still the node's)."""
        cmd = [*prefix, str(find_executable(package, executable)), *args]
        if ros_args:
            cmd += ['--ros-args', '-r', f'__node:={name}', *ros_args]
        log = open(self.log_dir / f'{name}.log', 'ab')
        full_env = dict(os.environ, PYTHONUNBUFFERED='1', **(env or {}))
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=full_env,
                                start_new_session=True,
                                preexec_fn=(lambda: os.nice(nice)) if nice else None)
        log.close()
        self.procs[name] = proc
        return proc

    def running(self, name: str) -> bool:
        proc = self.procs.get(name)
        return proc is not None and proc.poll() is None

    def stop(self, name: str, timeout: float = 20.0, interrupted: bool = False) -> int | None:
        """SIGINT, then SIGTERM after `timeout` s, then SIGKILL; the exit code.
        interrupted: the SIGINT was sent already (it is not sent twice)."""
        proc = self.procs.pop(name, None)
        if proc is None:
            return None
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 5.0),
                          (signal.SIGKILL, 5.0)):
            if proc.poll() is not None:
                break
            try:
                if not (interrupted and sig == signal.SIGINT):
                    os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        return proc.returncode

    def stop_all(self, timeout: float = 20.0, together: bool = False) -> dict:
        """Stop every process, the last started first, each as stop() does; together: send
        SIGINT to all of them at once and then wait (for processes whose shutdown does not
        depend on the others': the escalation of stop() still applies to each)."""
        names = list(reversed(self.procs))
        if together:
            for name in names:
                try:
                    os.killpg(self.procs[name].pid, signal.SIGINT)
                except ProcessLookupError:
                    pass
        return {name: self.stop(name, timeout, interrupted=together) for name in names}

    def forward_signals(self):
        """SIGINT/SIGTERM to this process raise KeyboardInterrupt, so callers can stop_all()."""
        def handler(signum, frame):
            raise KeyboardInterrupt
        signal.signal(signal.SIGTERM, handler)

    def wait_any_exit(self, names, timeout: float) -> str | None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for name in names:
                if not self.running(name):
                    return name
            time.sleep(0.05)
        return None
