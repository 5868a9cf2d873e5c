"""A node's parameter table: name, default, description, limits; checked without ROS.

Each simulator node keeps its table in a pure module (params.py, kinematic_params.py) so
tests can hold config/*.yaml to exactly the node's defaults and check ranges without
starting ROS; ros_params.py turns a table into declared, described ROS parameters.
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


def check_values(values: dict, table: list[Param]) -> None:
    """ValueError naming the parameter if a value is out of its range or choices."""
    by_name = {p.name: p for p in table}
    for name, value in values.items():
        p = by_name[name]
        if p.choices and value not in p.choices:
            raise ValueError(f"parameter {name}: {value!r} is not one of {list(p.choices)}")
        if isinstance(p.default, (int, float)) and not isinstance(p.default, bool):
            if not math.isfinite(float(value)):
                raise ValueError(f'parameter {name}: must be finite, got {value}')
            if p.low is not None and value < p.low:
                raise ValueError(f'parameter {name}: {value} < minimum {p.low}')
            if p.high is not None and value > p.high:
                raise ValueError(f'parameter {name}: {value} > maximum {p.high}')
