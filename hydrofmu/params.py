"""Parameter metadata: the one place where unit, meaning and valid range of every parameter live.

A model's parameters are a frozen dataclass deriving from :class:`Parameters`, whose fields are
declared with :func:`parameter`. That single declaration feeds

* validation (:meth:`Parameters.validate`, run on construction and on :func:`dataclasses.replace`),
* the FMU's variable list (name, unit, description, start, min, max) and the native FMU's check
  of the values (the generated ``variables.h``),
* the documentation tables (:func:`parameter_table`),
* reading parameter sets from files (:meth:`Parameters.from_mapping`).

Example::

    @dataclass(frozen=True)
    class LagParameters(Parameters):
        T: float = parameter(0.5, unit="s", description="lag time constant", gt=0)
        damped: float = parameter(0.0, unit="1", description="the lag's damping",
                                  choices={0: "none", 1: "as in the paper"})

A parameter that switches between forms of the equations (a flag, a PSS/E ICON) declares its
``choices``, each value with its meaning, instead of a range: any other value is refused with
the same words in Python and in the native FMU, and the documentation lists the choices.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Iterator, Mapping

from .units import UnitError, convert

_META_KEY = "hydrofmu"


class ParameterError(ValueError):
    """A parameter value, a data sheet entry or a parameter file entry is invalid.

    The message names the parameter (and the file or model it belongs to), the value given and
    what was expected.
    """


@dataclass(frozen=True)
class ParamInfo:
    """Metadata of one parameter field."""

    unit: str
    description: str
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple[tuple[float, str], ...] = ()
    """The values a switch takes, each with its meaning, in place of a range."""

    @property
    def minimum(self) -> float | None:
        """The lower bound as FMI writes it (inclusive)."""
        if self.choices:
            return min(value for value, _ in self.choices)
        return self.ge if self.ge is not None else self.gt

    @property
    def maximum(self) -> float | None:
        """The upper bound as FMI writes it (inclusive)."""
        if self.choices:
            return max(value for value, _ in self.choices)
        return self.le if self.le is not None else self.lt

    @property
    def values(self) -> tuple[float, ...]:
        """The values of the choices (none: any value in the range)."""
        return tuple(value for value, _ in self.choices)

    def range_text(self) -> str:
        """The valid range in words, e.g. '> 0' or '>= 0 and <= 1'; the choices, e.g.
        '0 (no jet deflector) or 1 (a jet deflector)'."""
        if self.choices:
            texts = [f"{value:g} ({meaning})" for value, meaning in self.choices]
            return " or ".join(texts) if len(texts) < 3 else \
                ", ".join(texts[:-1]) + " or " + texts[-1]
        parts = [f"{op} {bound:g}" for op, bound in
                 ((">", self.gt), (">=", self.ge), ("<", self.lt), ("<=", self.le))
                 if bound is not None]
        return " and ".join(parts) if parts else "any finite value"

    def accepts(self, value: float) -> bool:
        """Whether a (finite) value lies in the valid range (is one of the choices)."""
        if self.choices:
            return value in self.values
        return not ((self.gt is not None and not value > self.gt)
                    or (self.ge is not None and not value >= self.ge)
                    or (self.lt is not None and not value < self.lt)
                    or (self.le is not None and not value <= self.le))

    def refusal(self, label: str, name: str, value: float) -> str:
        """Why ``value`` is not valid, naming the parameter set, the parameter and the value
        (the native FMU writes the same words: ``variables.h`` carries them)."""
        if self.choices:
            return f"{label}: {name} = {value!r} must be {self.range_text()}"
        return (f"{label} parameter {name} = {value!r} {self.unit} is out of range: "
                f"expected {self.range_text()} ({self.description})")


def parameter(default: Any = dataclasses.MISSING, *, unit: str, description: str,
              gt: float | None = None, ge: float | None = None, lt: float | None = None,
              le: float | None = None, choices: Mapping[float, str] | None = None):
    """Declare a parameter field with its unit, meaning and valid range (bounds as given), or
    its ``choices`` (value -> meaning; a switch between forms of the equations).

    Without a default the field is required (data sheet entries are).
    """
    if choices is not None and (any(b is not None for b in (gt, ge, lt, le)) or not choices):
        raise TypeError(f"parameter {description!r}: choices or a range, not both")
    info = ParamInfo(unit=unit, description=description, gt=gt, ge=ge, lt=lt, le=le,
                     choices=tuple((float(v), text) for v, text in (choices or {}).items()))
    return field(default=default, metadata={_META_KEY: info})


def same_parameter(parameters: type, name: str):
    """The parameter ``name`` of the parameter set ``parameters`` declared again, with its
    default, unit, description and range, for a set that shares it (a unit whose turbine is
    also a model of its own); declared once, it cannot drift."""
    original = parameters.__dataclass_fields__[name]
    return field(default=original.default, metadata=original.metadata)


def param_info(f: dataclasses.Field) -> ParamInfo:
    """The metadata of a field declared with :func:`parameter`."""
    return f.metadata[_META_KEY]


@dataclass(frozen=True)
class Parameters:
    """Base of every parameter set: validates itself on construction.

    Subclasses set ``label`` (used in error messages) and may override :meth:`check_consistency`
    for constraints between fields (for example GMIN < GMAX).
    """

    label: ClassVar[str] = "model"

    def __post_init__(self) -> None:
        self.validate()

    @classmethod
    def fields(cls) -> Iterator[tuple[dataclasses.Field, ParamInfo]]:
        """The declared parameter fields, in declaration order, with their metadata."""
        for f in dataclasses.fields(cls):
            if _META_KEY in f.metadata:
                yield f, f.metadata[_META_KEY]

    def validate(self) -> None:
        """Check every field against its range, then the constraints between fields."""
        for f, info in self.fields():
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(
                    f"{self.label} parameter {f.name} = {value!r}: expected a number "
                    f"({info.description}, unit {info.unit})")
            if not math.isfinite(value) or not info.accepts(value):
                raise ParameterError(info.refusal(self.label, f.name, value))
        self.check_consistency()

    def check_consistency(self) -> None:
        """Constraints between fields; raise :class:`ParameterError` naming them."""

    def fail(self, message: str) -> None:
        """Raise a :class:`ParameterError` prefixed with this parameter set's label."""
        raise ParameterError(f"{self.label}: {message}")

    def as_dict(self) -> dict[str, float]:
        """The parameter values by field name."""
        return {f.name: getattr(self, f.name) for f, _ in self.fields()}

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], source: str) -> "Parameters":
        """Build from ``{name: {value = ..., unit = "..."}}`` as read from a TOML table.

        Every key must be a known parameter and every value must carry a unit: the parameter's
        or one of the same quantity, converted to it (``{ value = 50, unit = "ms" }`` is 0.05 s).
        Missing parameters take their defaults. ``source`` (file and table) prefixes errors.
        """
        known = {f.name: info for f, info in cls.fields()}
        values = {}
        for key, entry in mapping.items():
            if key not in known:
                raise ParameterError(
                    f"{source}: unknown key {key!r}; expected one of {', '.join(known)}")
            info = known[key]
            if not isinstance(entry, Mapping) or set(entry) != {"value", "unit"}:
                raise ParameterError(
                    f"{source}: {key} = {entry!r}: expected {{ value = <number>, "
                    f"unit = \"{info.unit}\" }}")
            try:
                values[key] = convert(entry["value"], entry["unit"], info.unit,
                                      f"{source}: {key}")
            except UnitError as error:
                raise ParameterError(str(error)) from None
        try:
            return cls(**values)
        except ParameterError as error:
            raise ParameterError(f"{source}: {error}") from None


def parameter_table(cls: type[Parameters]) -> list[dict[str, str]]:
    """One row per parameter: name, unit, default, valid range (or choices), description (for
    docs)."""
    return [{"name": f.name, "unit": info.unit,
             "default": "required" if f.default is dataclasses.MISSING else f"{f.default:.6g}",
             "range": info.range_text(), "description": info.description}
            for f, info in cls.fields()]
