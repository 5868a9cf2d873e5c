"""rl_nav_harness passes flake8 with the ament settings."""

from rl_nav_common.lint import flake8_report


def test_flake8():
    assert flake8_report(__file__) == ''
