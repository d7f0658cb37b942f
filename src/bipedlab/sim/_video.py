"""MP4 video of a run with MuJoCo's offscreen renderer (headless: ``MUJOCO_GL=egl`` or
``osmesa``), written by imageio-ffmpeg.

Where no OpenGL backend works, :func:`video_available` says so in one line (why, and how to get
one) and the run goes on without video.
"""

from __future__ import annotations

import os
from pathlib import Path

from bipedlab.sim import _mj
from bipedlab.sim._mj import mujoco

__all__ = ["VideoRecorder", "video_available"]

_HOW = (
    "install an OpenGL backend (EGL: apt-get install libegl1 libgl1, or OSMesa: "
    "apt-get install libosmesa6) and set MUJOCO_GL=egl or MUJOCO_GL=osmesa"
)
_STATUS: tuple[bool, str] | None = None


def video_available() -> tuple[bool, str]:
    """Whether offscreen rendering works here, and a one-line reason if not."""
    global _STATUS
    if _STATUS is None:
        backend = os.environ.get("MUJOCO_GL", "")
        if _mj.GL_IMPORT_ERROR is not None:
            _STATUS = (False, f"no video: {_mj.GL_IMPORT_ERROR}; {_HOW}")
            return _STATUS
        try:
            m = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
            r = mujoco.Renderer(m, 16, 16)
            r.close()
            _STATUS = (True, "")
        except Exception as exc:  # any backend failure means: no video
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            _STATUS = (
                False,
                f"no video: OpenGL backend MUJOCO_GL={backend!r} unavailable ({first}); {_HOW}",
            )
    return _STATUS


class VideoRecorder:
    """Renders the simulator every ``1/fps`` seconds of simulated time into an MP4.

    Args:
        sim: The :class:`~bipedlab.sim.Simulator`.
        path: Output ``.mp4`` file.
        fps: Frames per second of simulated time.
        width, height: Frame size [pixels].
    """

    def __init__(
        self, sim, path: str | Path, *, fps: int = 25, width: int = 480, height: int = 360
    ) -> None:
        import imageio.v2 as imageio

        self.path = Path(path)
        self.sim = sim
        self.fps = fps
        self._renderer = mujoco.Renderer(sim.model, height, width)
        opt = mujoco.MjvOption()
        self._opt = opt
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self._cam.trackbodyid = sim.model.body("base").id
        self._cam.distance = 2.8 * sim.robot.height
        self._cam.azimuth = 120.0
        self._cam.elevation = -15.0
        self._writer = imageio.get_writer(
            str(self.path), fps=fps, codec="libx264", quality=6, macro_block_size=8
        )
        self._next = 0.0
        self.frames = 0

    def capture(self, sim) -> None:
        """Render a frame if one is due at the simulator's time."""
        if sim.t + 1e-9 < self._next:
            return
        self._next += 1.0 / self.fps
        self._renderer.update_scene(sim.data, self._cam, self._opt)
        self._writer.append_data(self._renderer.render())
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()
        self._renderer.close()
