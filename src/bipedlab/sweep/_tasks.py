"""The registry of named task functions a sweep can run.

A sweep file names its task by a registry name (``task = "passive_basin_point"``), never by an
importable path, so a sweep file cannot make bipedlab import or run arbitrary code.

The task contract
-----------------
A task function has the signature ``task(params, seed: int) -> dict`` where

* ``params`` is the task's parameters: the sweep's ``[fixed]`` values merged with this task's
  point of the design, checked against the task's declaration (:mod:`bipedlab.sweep._params`)
  before any task of the sweep runs. A task declared by a parameter dataclass receives the built
  (validated) object; a task declared by a tuple of :class:`~bipedlab.sweep.Param` receives a
  ``dict`` of name to scalar (``bool``, ``int``, ``float`` or ``str``);
* ``seed`` is the task's own seed, an integer in ``[0, 2**63)`` derived from the sweep seed and the
  task id (:func:`bipedlab.sweep.task_seed`); a task that draws random numbers uses
  ``numpy.random.default_rng(seed)`` and nothing else, so its result is reproducible anywhere;

and it returns a dict with

* ``"status"``: ``"ok"`` (the simulation did what was asked), ``"fell"`` (the robot or walker fell:
  an outcome, not an error) or ``"error"`` (the task judged the point not simulable; prefer raising
  an exception, which the engine records the same way);
* ``"metrics"`` (optional, default empty): a flat dict of metric name to a scalar (``bool``,
  ``int``, ``float``, ``str`` or ``None``); numpy scalars are accepted;
* ``"message"`` (optional): a short one-line explanation (e.g. ``"fell_forward at stride 3"``).

A task that raises is recorded with status ``"error"`` and the exception's one-line message; a
task that passes the sweep's time limit is recorded with status ``"timeout"``; the sweep goes on.
A task must be a module-level function (so it can be pickled by reference and sent to a worker
process or a Dask worker).

Registering a task
------------------
The engine names no task module itself. Tasks come from the packages that own them:

* **Entry points** (how bipedlab's own packages and any installed package add tasks): in the
  distribution's ``pyproject.toml``::

      [project.entry-points."bipedlab.sweep_tasks"]
      passive_stride = "bipedlab.passive._sweep_tasks:passive_stride"

  The name is listed without importing anything; the module is imported when a sweep names the
  task (so listing names or checking another task's sweep file imports nothing of it). The
  object it names is a task function; its declaration is the parameter dataclass its first
  parameter is annotated with (so a provider need not import :mod:`bipedlab.sweep` at all), or
  the declaration the module registered with :func:`register_task` when it was imported.
  After adding an entry point to a checkout, reinstall it (``pip install -e .``) so that the
  metadata lists it.
* :func:`register_task` (for Python users, and for modules above the engine), also usable as a
  decorator.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, is_dataclass
from typing import Any

from bipedlab._errors import BackendUnavailableError, ParameterError, UnknownNameError
from bipedlab.parallel import STATUSES, TaskFunction
from bipedlab.sweep._params import Declaration, Param, declaration

#: The entry-point group tasks are registered under.
ENTRY_POINT_GROUP = "bipedlab.sweep_tasks"


@dataclass(frozen=True)
class TaskEntry:
    """A registered task.

    Attributes:
        name: The name sweep files use.
        func: The task function (module-level).
        description: One line shown in listings.
        declaration: Its parameter declaration (types, ranges, required names).
    """

    name: str
    func: Callable[..., dict[str, Any]]
    description: str
    declaration: Declaration

    @property
    def params(self) -> tuple[str, ...] | None:
        """The accepted parameter names, or ``None`` when the task accepts any."""
        return self.declaration.names

    @property
    def required(self) -> tuple[str, ...]:
        """The parameter names every task needs."""
        return self.declaration.required

    @property
    def module(self) -> str:
        """The module holding the function."""
        return getattr(self.func, "__module__", "?")

    @property
    def function(self) -> str:
        """The function's qualified name."""
        return getattr(self.func, "__qualname__", "?")

    def runner(self) -> TaskFunction:
        """The callable sent to workers: ``(params dict, seed) -> result`` (picklable)."""
        if self.declaration.cls is not None:
            return _WithParams(self.func, self.declaration.cls)
        return self.func


class _WithParams:
    """Builds a task's parameter object from its dict, then calls the task with it.

    Pickled by reference to the function and the class, so it travels to any worker.
    """

    def __init__(self, func: Callable[..., dict[str, Any]], cls: type) -> None:
        self.func = func
        self.cls = cls

    def __call__(self, params: dict[str, Any], seed: int) -> dict[str, Any]:
        return self.func(declaration(self.cls).validate(params), seed)


_REGISTRY: dict[str, TaskEntry] = {}


def _first_line(doc: str | None) -> str:
    return (inspect.cleandoc(doc).splitlines() or [""])[0] if doc else ""


def _annotated_params(func: Callable[..., Any]) -> type | None:
    """The parameter dataclass ``func``'s first parameter is annotated with, if any."""
    try:
        first = next(iter(inspect.signature(func).parameters))
        hint = typing.get_type_hints(func).get(first)
    except (StopIteration, TypeError, ValueError, NameError):
        return None
    return hint if isinstance(hint, type) and is_dataclass(hint) else None


def register_task(
    name: str,
    func: Callable[..., dict[str, Any]] | None = None,
    *,
    description: str = "",
    params: type | Sequence[Param] | None = None,
    check: Callable[[dict[str, Any]], Any] | None = None,
    replace: bool = False,
) -> Any:
    """Register a task function under ``name`` (in this process).

    Usable as ``register_task("name", func, ...)`` or as a decorator
    ``@register_task("name", params=MyParams)``.

    Args:
        name: The name sweep files use (``task = "name"``).
        func: A module-level function following the task contract (see module docstring).
        description: One line describing the task (default: the docstring's first line).
        params: The declaration: a frozen parameter dataclass (the task receives the built
            object), a tuple of :class:`Param` (the task receives a dict), or ``None``: the
            dataclass ``func``'s first parameter is annotated with, else any parameters.
        check: With ``Param`` specs, a callable that sees the whole parameter dict and raises
            :class:`~bipedlab.ParameterError` for conditions across parameters.
        replace: Allow replacing another function registered under the same name (registering
            the same function again is always allowed).

    Returns:
        ``func`` (or, without ``func``, a decorator that registers and returns its function).

    Raises:
        ParameterError: If the name is taken (and ``replace`` is false), ``func`` is not callable
            or the declaration is malformed.
    """
    if func is None:

        def deco(f: Callable[..., dict[str, Any]]) -> Callable[..., dict[str, Any]]:
            register_task(
                name, f, description=description, params=params, check=check, replace=replace
            )
            return f

        return deco
    if not callable(func):
        raise ParameterError("func", "a callable task(params, seed) -> dict", func)
    if not isinstance(name, str) or not name:
        raise ParameterError("name", "a non-empty task name", name)
    old = _REGISTRY.get(name)
    same = old is not None and (old.module, old.function) == (
        getattr(func, "__module__", "?"),
        getattr(func, "__qualname__", "?"),
    )
    if old is not None and not (same or replace):
        raise ParameterError(
            "name", "a task name not yet registered", name, hint="pass replace=True"
        )
    decl = declaration(params if params is not None else _annotated_params(func), check=check)
    _REGISTRY[name] = TaskEntry(name, func, description or _first_line(func.__doc__), decl)
    return func


@functools.cache
def _entry_points() -> dict[str, str]:
    """Task name -> ``"module:attr"`` from the installed distributions' entry points."""
    from importlib import metadata

    out: dict[str, str] = {}
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        out.setdefault(ep.name, ep.value)
    return out


def task_names() -> tuple[str, ...]:
    """All task names (registered and declared by entry points), sorted; imports no task."""
    return tuple(sorted({*_REGISTRY, *_entry_points()}))


def _load_entry_point(name: str, value: str) -> TaskEntry:
    module, _, attr = value.partition(":")
    try:
        obj: Any = importlib.import_module(module.strip())
        for part in attr.strip().split(".") if attr.strip() else ():
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise BackendUnavailableError(
            f"task {name!r}",
            f"entry point {value} cannot be loaded ({type(exc).__name__}: {exc})",
            "the package providing it is not installed or is broken",
        ) from None
    if name in _REGISTRY:  # the module registered it on import
        return _REGISTRY[name]
    if not callable(obj):
        raise BackendUnavailableError(
            f"task {name!r}", f"entry point {value} is not a task function", "fix its package"
        )
    register_task(name, obj)
    return _REGISTRY[name]


def task_entry(name: str) -> TaskEntry:
    """The :class:`TaskEntry` of a task name (imports the task's module if needed).

    Raises:
        UnknownNameError: If no task of that name is registered or declared.
        BackendUnavailableError: If the task's entry point cannot be loaded.
    """
    if name in _REGISTRY:
        return _REGISTRY[name]
    eps = _entry_points()
    if name in eps:
        return _load_entry_point(name, eps[name])
    raise UnknownNameError("task", name, task_names())


def get_task(name: str) -> Callable[..., dict[str, Any]]:
    """The task registered under ``name`` as a ``(params dict, seed) -> dict`` callable.

    For a task declared by a parameter dataclass, the callable builds the object from the dict
    (checking it) and calls the task function with it. Imports the task's module if needed.

    Raises:
        UnknownNameError: If no task of that name is registered.
    """
    return task_entry(name).runner()


__all__ = [
    "ENTRY_POINT_GROUP",
    "STATUSES",
    "TaskEntry",
    "TaskFunction",
    "get_task",
    "register_task",
    "task_entry",
    "task_names",
]
