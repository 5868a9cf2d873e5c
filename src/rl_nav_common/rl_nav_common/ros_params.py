"""Declaring a parameter table (param_table.Param) on a node, with full descriptors."""

from __future__ import annotations

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.exceptions import InvalidParameterValueException

from rl_nav_common.node_main import ConfigError
from rl_nav_common.param_table import Param, check_values


def descriptor(p: Param) -> ParameterDescriptor:
    d = ParameterDescriptor(description=p.description, read_only=p.read_only)
    constraints = []
    if p.choices:
        constraints.append(f'one of {list(p.choices)}')
    if p.length is not None:
        constraints.append(f'{p.length} values')
    d.additional_constraints = '; '.join(constraints)
    if isinstance(p.default, bool) or p.low is None:
        return d
    if isinstance(p.default, int):
        d.type = ParameterType.PARAMETER_INTEGER
        d.integer_range = [IntegerRange(from_value=int(p.low),
                                        to_value=int(p.high if p.high is not None else 2**62),
                                        step=1)]
    elif isinstance(p.default, float):
        d.type = ParameterType.PARAMETER_DOUBLE
        d.floating_point_range = [FloatingPointRange(
            from_value=float(p.low), to_value=float(p.high if p.high is not None else 1e300),
            step=0.0)]
    return d


def declare_table(node, table: list[Param]) -> dict:
    """Declare every parameter of table on node; {name: value}, checked (ConfigError)."""
    for p in table:
        try:
            node.declare_parameter(p.name, p.default, descriptor(p))
        except InvalidParameterValueException as exc:   # outside the descriptor's range
            raise ConfigError(f'parameter {p.name}: {exc}') from None
    values = {p.name: node.get_parameter(p.name).value for p in table}
    try:
        check_values(values, table)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return values
