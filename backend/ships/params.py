"""Vessel parameters as data: name, symbol, published value, unit, description, source.

A vessel is a tuple of :class:`Parameter` plus force functions. Runs never modify the published values:
:func:`resolve` builds a fresh ``dict`` of values for each run from the table, the absolute overrides
and the multiplicative scales, recomputing derived quantities (``m = rho * displacement``) from their
possibly overridden inputs unless the derived quantity is overridden itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

Values = Mapping[str, float]


class ParameterError(ValueError):
    """A parameter override names an unknown parameter or gives an unusable value.

    ``field`` names the offending parameter (for the API's error body); ``allowed`` lists the valid names.
    """

    def __init__(self, message: str, field: str, allowed: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.field = field
        self.allowed = allowed


@dataclass(frozen=True)
class Parameter:
    """One published quantity of a vessel.

    ``value`` is the true value in ``unit`` (Table 6's ``-725.0`` in units of 1e-5 is stored as -0.00725);
    ``description`` says how the source prints it. ``derived`` computes the value from other parameters
    (listed earlier in the table); for a derived parameter ``value`` is the formula at the published inputs.
    """

    name: str
    symbol: str
    value: float
    unit: str
    description: str
    source: str
    group: str
    derived: Callable[[Values], float] | None = None


class ParameterTable:
    """An ordered, read-only collection of :class:`Parameter` with override resolution."""

    def __init__(self, parameters: tuple[Parameter, ...]) -> None:
        names = [p.name for p in parameters]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"duplicate parameter names: {duplicates}")
        self._params = parameters
        self._by_name = MappingProxyType({p.name: p for p in parameters})
        self._published = MappingProxyType(self._evaluate({}, {}))
        for p in parameters:
            if p.derived is not None and not math.isclose(
                p.value, self._published[p.name], rel_tol=1e-12, abs_tol=0.0
            ):
                raise ValueError(f"{p.name}: stated value {p.value} != formula {self._published[p.name]}")

    def __iter__(self) -> Iterator[Parameter]:
        return iter(self._params)

    def __len__(self) -> int:
        return len(self._params)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __getitem__(self, name: str) -> Parameter:
        return self._by_name[name]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self._params)

    @property
    def published(self) -> Values:
        """The published values (derived ones evaluated), read-only."""
        return self._published

    def _check_names(self, given: Mapping[str, float], what: str) -> None:
        for name, value in given.items():
            if name not in self._by_name:
                raise ParameterError(
                    f"unknown parameter {name!r} in {what}; valid names: {', '.join(self.names)}",
                    field=name,
                    allowed=self.names,
                )
            if not math.isfinite(value):
                raise ParameterError(f"{what}[{name!r}] must be a finite number, got {value}", field=name)

    def resolve(
        self, overrides: Mapping[str, float] | None = None, scales: Mapping[str, float] | None = None
    ) -> dict[str, float]:
        """Values for one run: published values, then ``overrides`` (absolute), then ``scales``.

        A scale multiplies the overridden value when both name a parameter. Derived parameters are
        recomputed from the resulting inputs unless overridden themselves (a scale on a derived parameter
        multiplies its recomputed value).
        """
        overrides = dict(overrides or {})
        scales = dict(scales or {})
        self._check_names(overrides, "parameters")
        self._check_names(scales, "parameter_scale")
        return self._evaluate(overrides, scales)

    def _evaluate(self, overrides: Mapping[str, float], scales: Mapping[str, float]) -> dict[str, float]:
        values: dict[str, float] = {}
        for p in self._params:
            if p.name in overrides:
                value = float(overrides[p.name])
            elif p.derived is not None:
                value = float(p.derived(values))
            else:
                value = float(p.value)
            values[p.name] = value * float(scales.get(p.name, 1.0))
        return values
