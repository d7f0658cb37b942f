"""The control-side packages never import MuJoCo (project rule)."""

from __future__ import annotations

import subprocess
import sys


def test_packages_do_not_import_mujoco() -> None:
    code = (
        "import sys, bipedlab.kinematics, bipedlab.patterns, bipedlab.estimation, "
        "bipedlab.control; "
        "print('mujoco' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
