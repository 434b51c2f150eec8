"""Declare node parameters up front, with descriptors, from one table per node.

A node lists its parameters as :class:`Param` rows; :func:`declare` declares all of them
with a ``ParameterDescriptor`` (description, type, range, read-only) and returns their
values. ``config/<node>.yaml`` files are checked against the same table by the tests.
"""

from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Optional, Sequence

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
}


@dataclass(frozen=True)
class Param:
    """One parameter: name, default, description and optional constraints."""

    name: str
    default: Any
    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    read_only: bool = False

    def descriptor(self):
        """Build the ROS ParameterDescriptor of this parameter."""
        d = ParameterDescriptor(name=self.name, description=self.description,
                                read_only=self.read_only)
        d.type = _param_type(self.default)
        if self.choices:
            d.additional_constraints = 'one of: ' + ', '.join(self.choices)
        if self.low is not None or self.high is not None:
            lo = self.low if self.low is not None else -1e300
            hi = self.high if self.high is not None else 1e300
            if isinstance(self.default, bool):
                pass
            elif isinstance(self.default, int):
                d.integer_range = [IntegerRange(from_value=int(max(lo, -2**62)),
                                                to_value=int(min(hi, 2**62)), step=0)]
            elif isinstance(self.default, float):
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(lo), to_value=float(hi), step=0.0)]
        return d

    def check(self, value):
        """Return an error text if ``value`` violates the constraints, else None."""
        if self.choices and value not in self.choices:
            return f'parameter {self.name!r} is {value!r}; use one of {list(self.choices)}'
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if self.low is not None and value < self.low:
                return f'parameter {self.name!r} is {value}; it must be >= {self.low}'
            if self.high is not None and value > self.high:
                return f'parameter {self.name!r} is {value}; it must be <= {self.high}'
        return None


def _param_type(default):
    if isinstance(default, (list, tuple)):
        inner = type(default[0]) if default else str
        return {
            bool: ParameterType.PARAMETER_BOOL_ARRAY,
            int: ParameterType.PARAMETER_INTEGER_ARRAY,
            float: ParameterType.PARAMETER_DOUBLE_ARRAY,
            str: ParameterType.PARAMETER_STRING_ARRAY,
        }[inner]
    return _TYPES[type(default)]


def declare(node, params):
    """Declare every :class:`Param` on ``node``; return their values as attributes.

    Raises ValueError naming the parameter when a configured value breaks its constraints
    (a choice outside the list, a number outside its range).
    """
    values = {}
    for p in params:
        default = list(p.default) if isinstance(p.default, tuple) else p.default
        value = node.declare_parameter(p.name, default, p.descriptor()).value
        if isinstance(p.default, (list, tuple)) and value is not None:
            value = list(value)
        error = p.check(value)
        if error:
            raise ValueError(f'{node.get_name()}: {error}')
        values[p.name.replace('.', '_')] = value
    return SimpleNamespace(**values)
