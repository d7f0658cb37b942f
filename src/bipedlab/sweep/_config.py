"""Sweep files: TOML validated with pydantic; errors become a :class:`bipedlab.ConfigError`.

A sweep file never executes code: it names a registered task (see :mod:`bipedlab.sweep._tasks`)
and gives plain values. The format (``docs/sweeps.md`` has the full reference)::

    name = "toy_grid"          # optional; default: the file's stem
    task = "toy"               # a registered task name
    seed = 7                   # sweep seed (integer >= 0), default 0
    repeats = 1                # runs of each design point, each with its own seed
    timeout_s = 3600           # time limit of one task [s]; past it the task is "timeout"

    [fixed]                    # parameters passed unchanged to every task
    noise = 0.1

    [design]
    kind = "grid"              # "grid", "random" or "list"

    [design.params]            # grid: values, or start/stop/num (log = true: geometric)
    x = { start = -1.0, stop = 1.0, num = 5 }
    y = { values = [0.0, 0.5] }

A ``random`` design has ``samples = N`` and, per parameter, ``{ low, high }`` (uniform; ``log =
true`` log-uniform; ``integer = true`` integers in ``[low, high]``) or ``{ choices = [...] }``. A
``list`` design has ``points = [{ x = 1.0, y = 2.0 }, ...]``, every point with the same names.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    ValidationError,
    field_validator,
    model_validator,
)

from bipedlab._errors import ConfigError
from bipedlab.sweep._tasks import task_entry, task_names

Scalar = StrictBool | StrictInt | StrictFloat | StrictStr
Number = StrictInt | StrictFloat

#: Default time limit of one task [s] (one hour).
DEFAULT_TIMEOUT_S = 3600.0
#: Longest time limit of one task a sweep file may set [s] (one week).
MAX_TIMEOUT_S = 7 * 86_400.0

#: The most tasks one sweep file may expand to (a guard against a typo like ``num = 1e9``).
MAX_TASKS = 2_000_000

_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]*$"


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class GridAxis(_Model):
    """One grid parameter: explicit ``values``, or ``num`` points from ``start`` to ``stop``."""

    values: list[Scalar] | None = None
    start: Number | None = None
    stop: Number | None = None
    num: StrictInt | None = None
    log: StrictBool = False

    @model_validator(mode="after")
    def _check(self) -> GridAxis:
        ranged = (self.start, self.stop, self.num)
        if self.values is not None:
            if any(v is not None for v in ranged) or self.log:
                raise ValueError("give either values or start, stop and num, not both")
            if not self.values:
                raise ValueError("values must not be empty")
            if len({(type(v), v) for v in self.values}) != len(self.values):
                raise ValueError(f"values must be distinct, got {self.values!r}")
            return self
        if any(v is None for v in ranged):
            raise ValueError("give values, or all of start, stop and num")
        if not all(math.isfinite(float(v)) for v in (self.start, self.stop)):
            raise ValueError("start and stop must be finite")
        if self.num < 1:
            raise ValueError(f"bad range: num must be >= 1, got {self.num}")
        if self.num > 1 and self.start == self.stop:
            raise ValueError(f"bad range: start == stop == {self.start} with num = {self.num} > 1")
        if self.log and (self.start <= 0 or self.stop <= 0):
            raise ValueError(
                f"bad range: log = true needs start, stop > 0, got {self.start}, {self.stop}"
            )
        return self


class RandomAxis(_Model):
    """One random parameter: uniform in ``[low, high)`` (or log-uniform, or integer), or choices."""

    low: Number | None = None
    high: Number | None = None
    log: StrictBool = False
    integer: StrictBool = False
    choices: list[Scalar] | None = None

    @model_validator(mode="after")
    def _check(self) -> RandomAxis:
        if self.choices is not None:
            if self.low is not None or self.high is not None or self.log or self.integer:
                raise ValueError("give either choices or low and high, not both")
            if not self.choices:
                raise ValueError("choices must not be empty")
            return self
        if self.low is None or self.high is None:
            raise ValueError("give choices, or both low and high")
        if not (math.isfinite(float(self.low)) and math.isfinite(float(self.high))):
            raise ValueError("low and high must be finite")
        if not self.low < self.high:
            raise ValueError(f"bad range: need low < high, got low={self.low}, high={self.high}")
        if self.log and self.low <= 0:
            raise ValueError(f"bad range: log = true needs low > 0, got {self.low}")
        if self.log and self.integer:
            raise ValueError("log and integer cannot both be true")
        if self.integer and not (float(self.low).is_integer() and float(self.high).is_integer()):
            raise ValueError("integer = true needs integer low and high")
        return self


class GridDesign(_Model):
    """The full Cartesian product of the axes, in the order written (last axis fastest)."""

    kind: Literal["grid"]
    params: dict[str, GridAxis] = Field(min_length=1)


class RandomDesign(_Model):
    """``samples`` points drawn independently from each axis with the sweep seed."""

    kind: Literal["random"]
    samples: StrictInt = Field(ge=1)
    params: dict[str, RandomAxis] = Field(min_length=1)


class ListDesign(_Model):
    """An explicit list of points."""

    kind: Literal["list"]
    points: list[dict[str, Scalar]] = Field(min_length=1)


Design = GridDesign | RandomDesign | ListDesign
_DESIGNS: dict[str, type[_Model]] = {"grid": GridDesign, "random": RandomDesign, "list": ListDesign}


class SweepConfig(_Model):
    """A validated sweep: which task, which design, which seed.

    Attributes:
        name: Sweep name (default output directory ``results/<name>``).
        task: Registered task name.
        seed: Sweep seed, integer >= 0; each task's seed derives from it and the task id.
        repeats: Runs of each design point (replicates with their own seeds), >= 1.
        timeout_s: Time limit of one task [s], in (0, 604800], default 3600: a task still
            running after it is stopped and recorded with status ``"timeout"``.
        description: Free text shown in reports.
        fixed: Parameters passed unchanged to every task.
        design: The grid, random or list design.
        source: The file the sweep came from (``"<dict>"`` when built from a mapping).
        text: The file's text (recorded next to the results).
    """

    name: str = Field(pattern=_NAME_PATTERN, max_length=100)
    task: StrictStr
    seed: StrictInt = Field(default=0, ge=0, lt=2**63)
    repeats: StrictInt = Field(default=1, ge=1, le=100_000)
    timeout_s: Number = Field(default=DEFAULT_TIMEOUT_S, gt=0, le=MAX_TIMEOUT_S)
    description: StrictStr = ""
    fixed: dict[str, Scalar] = Field(default_factory=dict)
    design: Design
    source: str = "<dict>"
    text: str = ""

    @field_validator("task")
    @classmethod
    def _known_task(cls, v: str) -> str:
        from bipedlab._errors import UnknownNameError

        try:
            task_entry(v)
        except UnknownNameError as exc:  # a KeyError: pydantic only wraps ValueError
            raise ValueError(str(exc)) from None
        return v

    @property
    def swept(self) -> tuple[str, ...]:
        """The names of the parameters the design varies, in design order."""
        if isinstance(self.design, ListDesign):
            return tuple(self.design.points[0])
        return tuple(self.design.params)


_SCALAR_TAGS = ("bool", "int", "float", "str")


def _loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in _SCALAR_TAGS or "[" in str(part):
            continue  # union member tags pydantic adds to the location
        else:
            out += f".{part}" if out else str(part)
    return out


def _message(err: dict[str, Any]) -> str:
    kind = err.get("type", "")
    if kind == "missing":
        return "required field missing"
    if kind == "extra_forbidden":
        return "unknown field"
    loc = err.get("loc", ())
    if loc and loc[-1] in _SCALAR_TAGS:
        return f"expected a number, boolean or string, got {err.get('input')!r}"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return f"expected a table, got {err.get('input')!r}"
    msg = str(err.get("msg", "invalid"))
    for prefix in ("Value error, ", "Assertion failed, "):
        msg = msg.removeprefix(prefix)
    if "input" in err and not isinstance(err["input"], dict) and ", got " not in msg:
        msg += f", got {err['input']!r}"
    return msg.splitlines()[0]


def parse_sweep_config(
    data: dict[str, Any], *, source: str = "<dict>", text: str = "", default_name: str = "sweep"
) -> SweepConfig:
    """Validate a sweep given as a mapping (as a TOML file would parse).

    Args:
        data: The sweep, e.g. ``{"task": "toy", "design": {...}}``.
        source: Name used in error messages (the file path).
        text: The original text, kept for the record.
        default_name: The name when ``data`` has none.

    Returns:
        The validated :class:`SweepConfig`.

    Raises:
        ConfigError: Naming the first offending field.
    """
    if not isinstance(data, dict):
        raise ConfigError(source, None, f"expected a table of settings, got {type(data).__name__}")
    data = dict(data)
    data.setdefault("name", default_name)
    for reserved in ("source", "text"):
        if reserved in data:
            raise ConfigError(source, reserved, "unknown field")
    design = data.get("design")
    if design is not None and not isinstance(design, dict):
        raise ConfigError(source, "design", f"expected a table [design], got {design!r}")
    if isinstance(design, dict):
        kind = design.get("kind")
        if kind is None:
            raise ConfigError(
                source, "design.kind", "required field missing (grid, random or list)"
            )
        if kind not in _DESIGNS:
            raise ConfigError(
                source, "design.kind", f"expected one of grid, random, list, got {kind!r}"
            )
        try:
            data["design"] = _DESIGNS[kind].model_validate(design)
        except ValidationError as exc:
            err = exc.errors()[0]
            raise ConfigError(source, _loc(("design", *err["loc"])), _message(err)) from None
    try:
        cfg = SweepConfig.model_validate({**data, "source": source, "text": text})
    except ValidationError as exc:
        err = exc.errors()[0]
        raise ConfigError(source, _loc(err["loc"]) or None, _message(err)) from None
    _check_names(cfg)
    return cfg


def _check_names(cfg: SweepConfig) -> None:
    """Checks across fields: consistent list points, no overlaps, parameters the task knows."""
    src = cfg.source
    if isinstance(cfg.design, ListDesign):
        keys = list(cfg.design.points[0])
        seen: dict[str, int] = {}
        for i, point in enumerate(cfg.design.points):
            if list(point) != keys and set(point) != set(keys):
                raise ConfigError(
                    src,
                    f"design.points[{i}]",
                    f"every point needs the same names as point 0 ({', '.join(keys)}), "
                    f"got {', '.join(point) or 'none'}",
                )
            key = repr(sorted((k, type(v).__name__, v) for k, v in point.items()))
            if key in seen:
                raise ConfigError(
                    src,
                    f"design.points[{i}]",
                    f"duplicates point {seen[key]}; use repeats = N for replicates",
                )
            seen[key] = i
        where = "design.points[0]"
    else:
        where = "design.params"
    for name in cfg.swept:
        if name in cfg.fixed:
            raise ConfigError(src, f"fixed.{name}", "is also varied by the design; give it once")
    entry = task_entry(cfg.task)
    given = (*cfg.fixed, *cfg.swept)
    if entry.params is not None:
        for name in given:
            if name not in entry.params:
                field = f"fixed.{name}" if name in cfg.fixed else f"{where}.{name}"
                raise ConfigError(
                    src,
                    field,
                    f"unknown parameter of task {cfg.task!r}; choose one of: "
                    f"{', '.join(entry.params)}",
                )
    for name in entry.required:
        if name not in given:
            raise ConfigError(
                src, "fixed", f"task {cfg.task!r} needs parameter {name!r} (in [fixed] or design)"
            )
    from bipedlab.sweep._design import check_task_params

    check_task_params(cfg)


def load_sweep_config(path: str | Path) -> SweepConfig:
    """Read and validate a TOML sweep file.

    Args:
        path: The ``.toml`` file.

    Returns:
        The validated :class:`SweepConfig` (its ``name`` defaults to the file's stem).

    Raises:
        ConfigError: If the file cannot be read, is not valid TOML, or a field is wrong; the message
            names the file and the field.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(str(p), None, f"cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(str(p), None, "not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(p), None, f"TOML syntax error: {exc}") from None
    stem = p.stem if _valid_name(p.stem) else "sweep"
    _resolve_robot_files(data, p.parent)
    return parse_sweep_config(data, source=str(p), text=text, default_name=stem)


def _resolve_robot_files(data: Any, folder: Path) -> None:
    """Make every ``robot = "path/to/robot.toml"`` value of a sweep file (in ``[fixed]``, a grid's
    ``values``, a random design's ``choices`` or a list's points) absolute, relative to the
    sweep file's ``folder``; the task's check then loads it (a wrong path: a ConfigError naming
    the field before any task runs)."""

    def fix(v: Any) -> Any:
        if isinstance(v, str) and v.endswith(".toml") and not Path(v).is_absolute():
            return str((folder / v).resolve())
        return v

    if not isinstance(data, dict):
        return
    fixed = data.get("fixed")
    if isinstance(fixed, dict) and "robot" in fixed:
        fixed["robot"] = fix(fixed["robot"])
    design = data.get("design")
    if not isinstance(design, dict):
        return
    axis = design.get("params", {}).get("robot") if isinstance(design.get("params"), dict) else None
    if isinstance(axis, dict):
        for key in ("values", "choices"):
            if isinstance(axis.get(key), list):
                axis[key] = [fix(v) for v in axis[key]]
    points = design.get("points")
    if isinstance(points, list):
        for pt in points:
            if isinstance(pt, dict) and "robot" in pt:
                pt["robot"] = fix(pt["robot"])


def _valid_name(name: str) -> bool:
    import re

    return bool(re.match(_NAME_PATTERN, name))


__all__ = [
    "DEFAULT_TIMEOUT_S",
    "MAX_TASKS",
    "GridAxis",
    "GridDesign",
    "ListDesign",
    "RandomAxis",
    "RandomDesign",
    "SweepConfig",
    "load_sweep_config",
    "parse_sweep_config",
    "task_names",
]
