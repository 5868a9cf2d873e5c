"""A node's parameter table: name, default, description, limits; checked without ROS.

Every rl_nav node declares its parameters from such a table (ros_params.declare_table), so
the table is also what tests hold config/*.yaml to and what the parameter tables in docs/
list. A value is checked against its entry: choices, an inclusive numeric range (per element for
a list of numbers), finiteness of numbers, and the length of a list.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Param:
    name: str
    default: object
    description: str
    read_only: bool = True
    low: float | None = None       # inclusive numeric range, when given
    high: float | None = None
    choices: tuple = ()
    length: int | None = None      # exact length of a list value, when given


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_number(name: str, value, p: Param) -> None:
    if not math.isfinite(float(value)):
        raise ValueError(f'parameter {name}: must be finite, got {value}')
    if p.low is not None and value < p.low:
        raise ValueError(f'parameter {name}: {value} < minimum {p.low}')
    if p.high is not None and value > p.high:
        raise ValueError(f'parameter {name}: {value} > maximum {p.high}')


def check_value(p: Param, value) -> None:
    """ValueError naming the parameter if value breaks its entry."""
    if p.choices and value not in p.choices:
        raise ValueError(f'parameter {p.name}: {value!r} is not one of {list(p.choices)}')
    if _is_number(p.default):
        _check_number(p.name, value, p)
    elif isinstance(p.default, (list, tuple)):
        values = list(value)
        if p.length is not None and len(values) != p.length:
            raise ValueError(f'parameter {p.name}: need {p.length} values, got {values}')
        if p.default and _is_number(p.default[0]):
            for v in values:
                _check_number(p.name, v, p)


def check_values(values: dict, table: list[Param]) -> None:
    """check_value for every named value (ValueError naming the first one at fault)."""
    by_name = {p.name: p for p in table}
    for name, value in values.items():
        check_value(by_name[name], value)


def defaults(table: list[Param]) -> dict:
    return {p.name: p.default for p in table}
