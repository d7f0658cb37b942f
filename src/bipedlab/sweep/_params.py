"""Typed task parameters: what a task accepts, checked before any task of a sweep runs.

A task declares its parameters in one of two ways:

* **A frozen parameter dataclass** (the project's convention for parameters): one field per
  parameter, its type in the annotation (``float``, ``int``, ``bool``, ``str``, a ``Literal`` of
  choices, or any of these ``| None``), its default as the field default (a field without one is
  required), and its range checked in ``__post_init__`` with :func:`bipedlab._params.check_range`,
  raising a :class:`~bipedlab.ParameterError` naming the field. The class *is* the declaration:
  the engine checks the types strictly (a TOML ``true`` is not a number, ``2.5`` is not an
  integer), then builds the object, so every range check lives in one place, the parameter object
  that owns it. The task function receives the built object.
* **A tuple of** :class:`Param` **specs** (name, type, range or choices, default), for a task
  whose function takes the parameters as a plain ``dict`` (the task contract). An optional
  ``check`` callable sees the whole dict and may raise a :class:`~bipedlab.ParameterError` for
  conditions across parameters.

Types are strict: ``float`` accepts a TOML integer or float but not a boolean, and must be finite;
``int`` accepts only an integer; ``bool`` only ``true``/``false``; ``str`` only a string.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from bipedlab._errors import ParameterError

_TYPES: dict[type, str] = {
    bool: "true or false",
    int: "an integer",
    float: "a finite number",
    str: "a string",
}

#: The largest integer a parameter may hold (Parquet's int64).
_INT_LIMIT = 2**63


@dataclass(frozen=True)
class Param:
    """One typed parameter of a task whose function takes a ``dict``.

    Attributes:
        name: The parameter name (as written in the sweep file).
        type: ``float``, ``int``, ``bool`` or ``str``; ``object`` for any scalar (the task's own
            checks judge it).
        lo: Smallest value (``float`` and ``int``), or ``None`` for no bound.
        hi: Largest value, or ``None`` for no bound.
        lo_open: Whether ``lo`` itself is excluded.
        hi_open: Whether ``hi`` itself is excluded.
        choices: The accepted values (any type), or ``None``.
        required: Whether every task needs the parameter.
        unit: Unit shown in error messages (e.g. ``"rad"``).
        doc: One line describing it.
    """

    name: str
    type: type
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[Any, ...] | None = None
    required: bool = False
    unit: str = ""
    doc: str = ""

    def __post_init__(self) -> None:
        if self.type not in _TYPES and self.type is not object:
            raise ParameterError("type", "one of float, int, bool, str, object", self.type)
        if self.choices is not None and not self.choices:
            raise ParameterError("choices", "a non-empty tuple or None", self.choices)

    def check(self, value: Any) -> Any:
        """``value`` checked (and a TOML integer given for a ``float`` made a float).

        Raises:
            ParameterError: Naming this parameter, if the value has the wrong type or range.
        """
        if self.type is object and self.choices is None:
            return value
        v = check_type(self.name, value, self.type, self.choices)
        if self.type in (int, float):
            from bipedlab._params import check_range

            if self.lo is not None or self.hi is not None:
                check_range(
                    self.name,
                    v,
                    self.lo,
                    self.hi,
                    lo_open=self.lo_open,
                    hi_open=self.hi_open,
                    unit=self.unit,
                )
        return v


def check_type(name: str, value: Any, kind: type, choices: Sequence[Any] | None = None) -> Any:
    """Check ``value`` strictly against a scalar type (and choices); return it normalised.

    Raises:
        ParameterError: Naming ``name``, if ``value`` is not of type ``kind`` or not a choice.
    """
    if choices is not None:
        for c in choices:
            if type(c) is type(value) and c == value:
                return value
        raise ParameterError(name, f"one of {', '.join(repr(c) for c in choices)}", value)
    ok = (
        isinstance(value, bool)
        if kind is bool
        else (
            isinstance(value, int | float) and not isinstance(value, bool)
            if kind is float
            else (
                isinstance(value, int) and not isinstance(value, bool)
                if kind is int
                else isinstance(value, kind)
            )
        )
    )
    if not ok:
        raise ParameterError(name, _TYPES.get(kind, kind.__name__), value)
    if kind is float:
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(name, _TYPES[float], value)
    if kind is int and abs(value) >= _INT_LIMIT:
        raise ParameterError(name, "an integer of magnitude < 2**63", value)
    return value


@dataclass(frozen=True)
class _Field:
    name: str
    kind: type | None  # None: any scalar (the object's own checks judge it)
    choices: tuple[Any, ...] | None
    required: bool


def _field_kind(annotation: Any) -> tuple[type | None, tuple[Any, ...] | None]:
    """(scalar type, choices) of a dataclass field annotation; (None, None) when not a scalar."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return _field_kind(args[0])
        return None, None
    if origin is Literal:
        return None, tuple(typing.get_args(annotation))
    if annotation in _TYPES:
        return annotation, None
    return None, None


class Declaration:
    """The normalised parameter declaration of a task (built by :func:`declaration`).

    Attributes:
        cls: The parameter dataclass, or ``None`` for a ``Param``-tuple (or open) declaration.
        names: The accepted parameter names, or ``None`` to accept any.
        required: The names every task needs.
    """

    def __init__(
        self,
        *,
        cls: type | None,
        fields: Mapping[str, _Field | Param] | None,
        check: Callable[[dict[str, Any]], Any] | None = None,
    ) -> None:
        self.cls = cls
        self._fields = dict(fields) if fields is not None else None
        self._check = check
        self.names: tuple[str, ...] | None = (
            tuple(self._fields) if self._fields is not None else None
        )
        self.required: tuple[str, ...] = tuple(
            n for n, f in (self._fields or {}).items() if f.required
        )

    def validate(self, params: Mapping[str, Any]) -> Any:
        """Check ``params``; return what the task function receives (object or dict).

        Raises:
            ParameterError: Naming the offending parameter (``"params"`` for an unknown name).
        """
        if self._fields is not None:
            for k in params:
                if k not in self._fields:
                    raise ParameterError(
                        k, f"a parameter of this task ({', '.join(self._fields) or 'none'})", k
                    )
            for k in self.required:
                if k not in params:
                    raise ParameterError(k, "a value (the parameter is required)", None)
        clean = {}
        for k, v in params.items():
            f = (self._fields or {}).get(k)
            if isinstance(f, Param):
                clean[k] = f.check(v)
            elif isinstance(f, _Field) and (f.kind is not None or f.choices is not None):
                clean[k] = check_type(k, v, f.kind or object, f.choices)
            else:
                clean[k] = v
        if self.cls is not None:
            try:
                return self.cls(**clean)
            except ParameterError:
                raise
            except (TypeError, ValueError) as exc:
                raise ParameterError("params", "values the task accepts", str(exc)) from None
        if self._check is not None:
            self._check(dict(clean))
        return dict(params)


def declaration(
    params: type | Sequence[Param] | None, *, check: Callable[[dict[str, Any]], Any] | None = None
) -> Declaration:
    """Normalise a task's parameter declaration.

    Args:
        params: A (frozen) parameter dataclass, a sequence of :class:`Param`, or ``None`` to accept
            any parameters unchecked.
        check: For ``Param`` declarations: a callable seeing the whole checked ``dict`` that
            raises :class:`~bipedlab.ParameterError` for conditions across parameters.

    Raises:
        ParameterError: If ``params`` is none of these, or names a parameter twice.
    """
    if params is None:
        return Declaration(cls=None, fields=None, check=check)
    if isinstance(params, type) and dataclasses.is_dataclass(params):
        if check is not None:
            raise ParameterError("check", "None with a dataclass (its __post_init__ checks)", check)
        return _dataclass_declaration(params)
    if isinstance(params, Sequence) and not isinstance(params, str):
        out: dict[str, Param] = {}
        for p in params:
            if not isinstance(p, Param):
                raise ParameterError("params", "Param specs", p)
            if p.name in out:
                raise ParameterError("params", "distinct parameter names", p.name)
            out[p.name] = p
        return Declaration(cls=None, fields=out, check=check)
    raise ParameterError("params", "a parameter dataclass, a tuple of Param, or None", params)


@functools.cache
def _dataclass_declaration(cls: type) -> Declaration:
    hints = typing.get_type_hints(cls)
    fields = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        kind, choices = _field_kind(hints.get(f.name, Any))
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        fields[f.name] = _Field(f.name, kind, choices, required)
    return Declaration(cls=cls, fields=fields)
