"""mypy on the controller layer and the control laws passes (issue 9): every function typed, no
explicit ``Any`` anywhere in ``bipedlab.controllers`` and ``bipedlab.control`` (configuration in
pyproject.toml's ``[tool.mypy]``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_mypy_controllers_and_control() -> None:
    pytest.importorskip("mypy")
    res = subprocess.run(
        [sys.executable, "-m", "mypy", "src/bipedlab/controllers", "src/bipedlab/control"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stdout + res.stderr
