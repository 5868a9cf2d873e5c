"""Declaring a node's parameters from a table: name, default, description (read-only)."""

from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor


def declare(node, table) -> dict:
    """Declare every (name, default, description) and return {name: value}."""
    values = {}
    for name, default, description in table:
        node.declare_parameter(name, default, ParameterDescriptor(
            description=description, read_only=True))
        values[name] = node.get_parameter(name).value
    return values
