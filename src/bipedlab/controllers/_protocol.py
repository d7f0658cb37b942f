"""The contract every composed controller of bipedlab fulfils (pure typing, no MuJoCo).

A robot loop - the simulator's :func:`bipedlab.sim.run_closed_loop`, a real robot's servo loop,
or a plain Python loop replaying logged sensor data - drives a controller only through this
protocol::

    ctl.reset()
    q0 = ctl.initial_q()          # put the robot there (servos), let it settle
    obs = read_sensors()
    while running:
        cmd = ctl.step(obs)       # once per control period
        send_to_servos(cmd.q)
        obs = read_sensors()

The controller keeps all its state inside; it reads nothing but the :class:`Observation` it is
given and never asks the simulator for ground truth, so the same object runs unchanged on a
robot, in MuJoCo, or on recorded data.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from bipedlab._typing import FloatArray
from bipedlab.controllers._types import JointCommand, Observation

__all__ = ["Controller"]


@runtime_checkable
class Controller(Protocol):
    """A per-tick whole-robot controller: sensor readings in, joint references out.

    Implementations: :class:`~bipedlab.controllers.WalkingController`,
    :class:`~bipedlab.controllers.LandingWalker`,
    :class:`~bipedlab.controllers.RunningController`.

    The contract:

    * :meth:`reset` puts the controller back to its first tick (pattern clock at 0, every filter,
      integrator and landing state cleared). Calling :meth:`reset` and then feeding the same
      observations gives the same commands, bit for bit (the controller holds no randomness and
      reads no clock).
    * :meth:`initial_q` is the joint configuration the robot must stand in before the first
      :meth:`step`; it does not change the controller's state.
    * :meth:`step` is called once per control period with the newest :class:`Observation` and
      returns the :class:`JointCommand` for the servos (12 finite joint angles [rad], left leg
      first) plus named values to log. It must not keep a reference to ``obs``'s arrays beyond
      the call (a driver may reuse its buffers).
    """

    def reset(self) -> None:
        """Back to the first tick; all internal state cleared."""
        ...

    def initial_q(self) -> FloatArray:
        """Joint references (12,) [rad] of the first tick (a fresh array)."""
        ...

    def step(self, obs: Observation) -> JointCommand:
        """One control tick.

        Args:
            obs: The sensor readings of this tick.

        Returns:
            The joint references for the servos and the values to log.
        """
        ...
