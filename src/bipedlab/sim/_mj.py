"""The one place bipedlab imports MuJoCo.

Before the import, ``MUJOCO_GL`` defaults to ``egl`` (headless rendering; a user's own setting
wins). MuJoCo's import itself fails when ``MUJOCO_GL`` names a backend whose library is missing
(e.g. ``osmesa`` without libOSMesa); then MuJoCo is imported again with rendering disabled, so
simulation still works, and :data:`GL_IMPORT_ERROR` keeps the reason for the "no video" message.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

#: Why MuJoCo's OpenGL layer failed to load (``None`` if it loaded).
GL_IMPORT_ERROR: str | None = None

try:
    import mujoco
except Exception as _exc:  # a broken GL backend must not stop simulation
    GL_IMPORT_ERROR = (
        f"MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} failed to load "
        f"({type(_exc).__name__}: {str(_exc).splitlines()[0] if str(_exc) else ''})"
    )
    for _k in [k for k in sys.modules if k == "mujoco" or k.startswith("mujoco.")]:
        del sys.modules[_k]
    os.environ["MUJOCO_GL"] = "disable"
    import mujoco

__all__ = ["GL_IMPORT_ERROR", "mujoco"]
