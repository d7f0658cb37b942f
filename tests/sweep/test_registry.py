"""Tasks come to the engine from the packages that own them; the engine imports none of them."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

from bipedlab import ConfigError, ParameterError
from bipedlab._params import check_range
from bipedlab.sweep import (
    Param,
    get_task,
    parse_sweep_config,
    register_task,
    run_sweep,
    task_entry,
    task_names,
)
from bipedlab.sweep import _tasks as tasks_module

SRC = Path(__file__).resolve().parents[2] / "src"


def _modules_after(code: str) -> set[str]:
    """The modules a fresh interpreter has imported after running ``code``."""
    prog = code + "\nimport json, sys; print(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", prog],
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"},
    ).stdout
    return set(json.loads(out.strip().splitlines()[-1]))


def test_engine_and_executors_import_no_task_package():
    mods = _modules_after("import bipedlab.sweep")
    assert not any(m.startswith(("bipedlab.experiments", "bipedlab.passive")) for m in mods)
    mods = _modules_after("import bipedlab.parallel")
    assert not any(m.startswith(("bipedlab.sweep", "bipedlab.passive")) for m in mods)


def test_task_names_are_listed_without_importing_task_modules():
    mods = _modules_after(
        "from bipedlab.sweep import task_names\n"
        "n = task_names()\n"
        "assert {'landing_trial', 'running_trial', 'passive_stride', 'passive_basin_point', "
        "'toy', 'empty'} <= set(n), n"
    )
    assert not any(m.startswith(("bipedlab.experiments", "bipedlab.passive")) for m in mods)


def test_checking_a_landing_sweep_file_does_not_import_mujoco():
    root = Path(__file__).resolve().parents[2]
    mods = _modules_after(
        "from bipedlab.sweep import load_sweep_config\n"
        f"load_sweep_config({str(root / 'examples' / 'landing_robustness.toml')!r})\n"
        f"load_sweep_config({str(root / 'examples' / 'running_speed.toml')!r})"
    )
    assert "bipedlab.experiments.landing" in mods  # the declaration was read ...
    assert "mujoco" not in mods  # ... without the simulator


def test_report_uses_only_the_public_sweep_api():
    report = SRC / "bipedlab" / "report"
    for f in report.glob("*.py"):
        text = f.read_text()
        assert "bipedlab.sweep._" not in text, f.name


@dataclass(frozen=True)
class _ShiftParams:
    """Parameters of the test task: ``a`` in [0, 1], ``b`` an integer."""

    a: float
    b: int = 1

    def __post_init__(self) -> None:
        check_range("a", self.a, 0.0, 1.0)


def _shift(p: _ShiftParams, seed: int) -> dict:
    return {"status": "ok", "metrics": {"value": p.a + p.b}}


def test_a_dataclass_is_the_declaration(tmp_path):
    register_task("test_shift", _shift, description="test task", replace=True)
    entry = task_entry("test_shift")
    assert entry.params == ("a", "b") and entry.required == ("a",)
    good = {"task": "test_shift", "design": {"kind": "list", "points": [{"a": 0.5}, {"a": 1}]}}
    s = run_sweep(good, out=tmp_path / "ok", workers=1, progress=False)
    assert s.by_status == {"ok": 2}
    assert get_task("test_shift")({"a": 0.25, "b": 2}, 0)["metrics"]["value"] == 2.25
    for bad, field in (
        ({"a": 1.5}, "design.points[0].a"),  # out of the range __post_init__ checks
        ({"a": True}, "design.points[0].a"),  # a boolean is not a number
        ({"a": 0.5, "b": 2.0}, "design.points[0].b"),  # 2.0 is not an integer
        ({"b": 2}, "fixed"),  # a is required
    ):
        with pytest.raises(ConfigError) as info:
            parse_sweep_config({"task": "test_shift", "design": {"kind": "list", "points": [bad]}})
        assert info.value.field == field, (bad, info.value)


def test_param_specs_and_cross_check():
    def check(p):
        if p.get("lo", 0) > p.get("hi", 1):
            raise ParameterError("lo", "<= hi", p["lo"])

    register_task(
        "test_specs",
        _dict_task,
        params=(Param("lo", float, lo=0.0), Param("hi", float), Param("tag", str, choices=("u",))),
        check=check,
        replace=True,
    )
    parse_sweep_config({"task": "test_specs", "design": {"kind": "list", "points": [{"lo": 1}]}})
    for bad in ({"lo": -1.0}, {"tag": "v"}, {"lo": 2.0, "hi": 1.0}, {"hi": "x"}):
        with pytest.raises(ConfigError) as info:
            parse_sweep_config({"task": "test_specs", "design": {"kind": "list", "points": [bad]}})
        assert info.value.field.startswith("design.points[0]."), info.value


def _dict_task(params: dict, seed: int) -> dict:
    return {"status": "ok"}


def test_register_task_as_decorator_and_name_clash():
    @register_task("test_deco", params=(Param("z", int),), replace=True)
    def deco(params: dict, seed: int) -> dict:
        """Decorated task."""
        return {"status": "ok"}

    assert task_entry("test_deco").description == "Decorated task."
    register_task("test_deco", deco)  # the same function again: fine
    with pytest.raises(ParameterError):
        register_task("test_deco", _dict_task)  # another function under a taken name


def test_an_installed_distribution_adds_a_task_by_entry_point(tmp_path, monkeypatch):
    """A package that never imports bipedlab.sweep registers a task through its metadata."""
    (tmp_path / "thirdparty_tasks.py").write_text(
        textwrap.dedent(
            '''
            from dataclasses import dataclass

            @dataclass(frozen=True)
            class DoubleParams:
                v: float = 1.0

                def __post_init__(self):
                    from bipedlab._params import check_range
                    check_range("v", self.v, 0.0)

            def double(p: DoubleParams, seed: int) -> dict:
                """Doubles v."""
                return {"status": "ok", "metrics": {"twice": 2 * p.v}}
            '''
        )
    )
    dist = tmp_path / "thirdparty_tasks-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: thirdparty-tasks\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[bipedlab.sweep_tasks]\ntp_double = thirdparty_tasks:double\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    tasks_module._entry_points.cache_clear()
    try:
        assert "tp_double" in task_names()
        assert "thirdparty_tasks" not in sys.modules  # listed, not imported
        entry = task_entry("tp_double")
        assert entry.params == ("v",) and entry.description == "Doubles v."
        with pytest.raises(ConfigError) as info:
            parse_sweep_config(
                {"task": "tp_double", "design": {"kind": "list", "points": [{"v": -1.0}]}}
            )
        assert info.value.field == "design.points[0].v"
        assert get_task("tp_double")({"v": 2.0}, 0)["metrics"]["twice"] == 4.0
    finally:
        tasks_module._entry_points.cache_clear()
        tasks_module._REGISTRY.pop("tp_double", None)
