"""flake8 with the ament settings (max line 99), for each package's test/ (colcon test)."""

from __future__ import annotations

import pathlib
import subprocess
import sys


def flake8_report(test_file: str) -> str:
    """flake8's findings over the package that holds test_file's test/ folder ('' = clean)."""
    package = pathlib.Path(test_file).resolve().parents[1]
    result = subprocess.run([sys.executable, '-m', 'flake8', '--max-line-length', '99',
                             '--extend-ignore', 'W503', str(package)],
                            capture_output=True, text=True)
    return (result.stdout + result.stderr).strip()
