"""Parameter tables checked without ROS: ranges, choices, finiteness, list lengths."""

import math

import pytest

from rl_nav_common.param_table import Param, check_value, check_values, defaults

TABLE = [
    Param('mode', 'train', 'what to do', choices=('train', 'evaluate')),
    Param('rate', 0.5, 'a rate', low=0.0, high=1.0),
    Param('count', 3, 'a count', low=1),
    Param('goal', [0.0, 0.0], 'x, y', length=2),
    Param('widths', [64, 64], 'layer widths', low=1),
    Param('name', '', 'free text'),
]


def test_defaults_pass_and_are_listed():
    check_values(defaults(TABLE), TABLE)
    assert defaults(TABLE)['count'] == 3


@pytest.mark.parametrize('name,value,reason', [
    ('mode', 'fast', "'fast' is not one of ['train', 'evaluate']"),
    ('rate', 1.5, '1.5 > maximum 1.0'),
    ('rate', math.nan, 'must be finite'),
    ('count', 0, '0 < minimum 1'),
    ('goal', [1.0], 'need 2 values'),
    ('goal', [1.0, math.inf], 'must be finite'),
    ('widths', [64, 0], '0 < minimum 1'),
])
def test_a_bad_value_names_the_parameter_and_the_reason(name, value, reason):
    entry = {p.name: p for p in TABLE}[name]
    with pytest.raises(ValueError) as exc:
        check_value(entry, value)
    assert str(exc.value).startswith(f'parameter {name}: ') and reason in str(exc.value)
