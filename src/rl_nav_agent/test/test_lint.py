"""flake8 with the ament settings (max line 99) over this package."""

import pathlib
import subprocess
import sys

PACKAGE = pathlib.Path(__file__).resolve().parents[1]


def test_flake8():
    result = subprocess.run([sys.executable, '-m', 'flake8', '--max-line-length', '99',
                             '--extend-ignore', 'W503', str(PACKAGE)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
