"""evaluate's summary (rates, SPL), the metrics CSV and curve, the process launcher."""

import contextlib
import os
import sys
import time

import pytest

from rl_nav_msgs.msg import EpisodeResult
from rl_nav_tools.run.evaluate import summarize, table
from rl_nav_tools.run.launcher import Launcher, find_executable
from rl_nav_agent.training.metrics import MetricsLog, plot_learning_curve, read_metrics


def result(outcome, steps, path, straight, ret=1.0, seed=0):
    return EpisodeResult(outcome=outcome, steps=steps, path_length=path,
                         start_goal_distance=straight, episode_return=ret, world_seed=seed)


def test_summary_rates_and_spl():
    rs = [result(EpisodeResult.OUTCOME_GOAL_REACHED, 10, 4.0, 2.0, seed=1),
          result(EpisodeResult.OUTCOME_GOAL_REACHED, 20, 3.0, 3.0, seed=2),
          result(EpisodeResult.OUTCOME_COLLISION, 5, 1.0, 2.0, seed=3),
          result(EpisodeResult.OUTCOME_TIMEOUT, 400, 9.0, 5.0, seed=4)]
    s = summarize(rs)
    assert s['success_rate'] == 0.5 and s['collision_rate'] == 0.25
    assert s['timeout_rate'] == 0.25
    assert s['spl'] == pytest.approx((2.0 / 4.0 + 3.0 / 3.0) / 4)
    assert s['mean_steps'] == pytest.approx(108.75)
    assert s['seeds'] == [1, 2, 3, 4] and s['outcomes'][2] == 'collision'
    assert 'SPL' in table(s) and '50.0%' in table(s)
    assert summarize([]) == {'episodes': 0}


def test_metrics_append_across_restarts_and_plot(tmp_path):
    path = tmp_path / 'metrics.csv'
    log = MetricsLog(path)
    log.write({'env_steps': 10, 'episodes': 1, 'success_rate': 0.0, 'mean_return': -3})
    log.close()
    log = MetricsLog(path)            # a resumed trainer appends, no second header
    log.write({'env_steps': 20, 'episodes': 2, 'success_rate': 0.5, 'mean_return': 1})
    log.close()
    rows = read_metrics(path)
    assert [r['env_steps'] for r in rows] == ['10', '20']
    png = plot_learning_curve(path, tmp_path / 'curve.png')
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def fake_executable(tmp_path, monkeypatch, name: str, body: str):
    """An executable `name` of package fake_pkg on AMENT_PREFIX_PATH, running `body` (Python)
    after it prints "ready"."""
    exe = tmp_path / 'prefix' / 'lib' / 'fake_pkg' / name
    exe.parent.mkdir(parents=True, exist_ok=True)
    exe.write_text(f'#!{sys.executable}\nimport signal, sys, time\n'
                   f'print("ready", flush=True)\n{body}')
    exe.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH',
                       f"{tmp_path / 'prefix'}:{os.environ.get('AMENT_PREFIX_PATH', '')}")
    return exe


@contextlib.contextmanager
def launched(tmp_path, names, executable: str):
    """A Launcher with `executable` started under each name, once each has printed
    "ready"; whatever is still running is killed at the end, pass or fail."""
    launcher = Launcher(tmp_path / 'logs')
    try:
        for name in names:
            launcher.start(name, 'fake_pkg', executable)
        deadline = time.monotonic() + 20
        while not all(b'ready' in (tmp_path / 'logs' / f'{n}.log').read_bytes()
                      for n in names):
            assert time.monotonic() < deadline, 'the fake executables never printed ready'
            time.sleep(0.05)
        yield launcher
    finally:
        for proc in launcher.procs.values():
            proc.kill()
            proc.wait()


def test_launcher_escalates_to_sigkill_when_signals_are_ignored(tmp_path, monkeypatch):
    exe = fake_executable(tmp_path, monkeypatch, 'stubborn',
                          'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
                          'signal.signal(signal.SIGTERM, signal.SIG_IGN)\n'
                          'time.sleep(60)\n')
    assert find_executable('fake_pkg', 'stubborn') == exe
    with launched(tmp_path, ['stubborn'], 'stubborn') as launcher:
        code = launcher.stop('stubborn', timeout=0.5)
    assert code == -9                  # SIGINT and SIGTERM ignored, SIGKILL worked
    with pytest.raises(FileNotFoundError, match='no executable'):
        find_executable('fake_pkg', 'missing')


def test_launcher_stops_all_together_with_one_sigint_each(tmp_path, monkeypatch):
    """stop_all(together=True): every process gets its SIGINT before any has exited (their
    shutdowns overlap instead of adding up), and only one (a second one would interrupt a
    node's shutdown)."""
    # prints when its first SIGINT came and when it exits, 0.5 s later; exit code 3 if a
    # second SIGINT arrived meanwhile
    fake_executable(tmp_path, monkeypatch, 'slow_exit',
                    'hits = []\n'
                    'signal.signal(signal.SIGINT, lambda *a: hits.append(time.time()))\n'
                    'while not hits:\n    time.sleep(0.01)\n'
                    'time.sleep(0.5)\n'
                    'print("times", hits[0], time.time(), flush=True)\n'
                    'sys.exit(0 if len(hits) == 1 else 3)\n')
    names = [f'p{i}' for i in range(4)]
    with launched(tmp_path, names, 'slow_exit') as launcher:
        assert launcher.stop_all(timeout=10.0, together=True) == {n: 0 for n in names}
        assert not launcher.procs
    times = [[float(x) for x in (tmp_path / 'logs' / f'{n}.log').read_text()
              .split('times')[1].split()] for n in names]
    assert max(sigint for sigint, _ in times) < min(exit_ for _, exit_ in times), times


def test_bag_summary_says_which_episodes_it_cannot_draw(tmp_path):
    from rl_nav_tools.run.bag_summary import render
    drawable = {'trajectory': [(0.5, 0.5, 0.0), (1.0, 1.0, 0.0)], 'goal': (2.0, 2.0),
                'seed': 1000000, 'outcome': 'goal'}
    cut = {**drawable, 'trajectory': [(0.5, 0.5, 0.0)]}
    no_goal = {**drawable, 'goal': None}
    paths, skipped = render([drawable, cut, no_goal], tmp_path, 'random_obstacles')
    assert len(paths) == 1 and paths[0].exists()
    assert skipped == [(1, '1 pose(s) recorded'), (2, 'no goal recorded')]
