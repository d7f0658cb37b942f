"""2-DOF torque (force) controller of seed 001 eqs. (23)-(27), discretised exactly.

Plant: ``y = g (u - u_e)`` with ``u`` the commanded displacement, i.e. ``P = g / s`` from the
rate ``omega = du/dt``. For the foot torque of eq. (23), ``tau = -k_e (q - q_e)``, so
``g = -k_e``; for the vertical force difference of eq. (33) ``g = +k_z`` (raising foot 1 by
``dz_b/2`` and lowering foot 2 by ``dz_b/2`` adds ``k_z dz_b`` to ``f2z - f1z``).

With first-order ``G_r = 1/(T_r s + 1)`` and ``Q = 1/(T_q s + 1)`` the filters of eqs. (25)-(26)
contain ``1/P = s/g`` (improper on its own) but their products are proper::

    C_A = Q / ((1-Q) P)             = 1 / (g T_q)                    (a static gain)
    C_B = G_r / ((1-G_r)(1-Q) P)    = (1 / (g T_r)) (1 + 1/(T_q s))  (a PI: one integrator)

and eq. (27) adds a second integrator (``q = integral of omega``). We design in discrete time
for the servo period ``dt`` with the ZOH plant ``P(z) = g dt / (z - 1)`` and the ZOH targets
``G_r(z) = (1-a_r)/(z-a_r)``, ``Q(z) = (1-a_q)/(z-a_q)``, ``a = exp(-dt/T)``::

    C_A(z) = (1 - a_q) / (g dt)
    C_B(z) = (1 - a_r)(z - a_q) / (g dt (z - 1))

which is causal and gives exactly ``y = G_r(z) y_ref - g (1-Q(z))(1-G_r(z)) u_e``: the step
response is ``1 - a_r^n`` (63.2 % at n dt = T_r) and the continuous ones are recovered as
dt -> 0 (C_A -> 1/(g T_q), C_B -> (1/(g T_r))(1 + 1/(T_q s))). Per tick::

    e(k)      = y_ref(k) - y(k)
    u_B(k)    = u_B(k-1) + c_B (e(k) - a_q e(k-1)),      c_B = (1 - a_r)/(g dt)
    omega(k)  = -c_A y(k) + u_B(k),                      c_A = (1 - a_q)/(g dt)
    u(k+1)    = u(k) + dt omega(k)                       (eq. (27))
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bipedlab._errors import ParameterError
from bipedlab._params import check_range

__all__ = ["TwoDofParams", "TwoDofTorqueController"]


def _finite(name: str, value: object) -> float:
    """``check_range(name, value)`` with a fast path for finite floats (per-tick inputs)."""
    if isinstance(value, float) and math.isfinite(value):
        return float(value)
    return check_range(name, value)


@dataclass(frozen=True)
class TwoDofParams:
    """Parameters of :class:`TwoDofTorqueController`.

    Fields:
        dt: servo period [s], > 0.
        plant_gain: g of the plant y = g (u - u_e) [output unit per input unit], != 0
            (foot torque: -k_e [N m/rad]; force difference: +k_z [N/m]).
        ref_time_constant_s: T_r of G_r = 1/(T_r s + 1) [s], > 0.
        q_time_constant_s: T_q of Q = 1/(T_q s + 1) [s], > 0.
        release_time_constant_s: time constant with which the output returns to 0 while the
            controller is inactive (foot not in contact) [s], > 0.
        output_limit: largest |u| [input unit], > 0, or ``None`` for none.
    """

    dt: float
    plant_gain: float
    ref_time_constant_s: float
    q_time_constant_s: float
    release_time_constant_s: float = 0.05
    output_limit: float | None = None

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        g = check_range("plant_gain", self.plant_gain)
        if g == 0.0:
            raise ParameterError("plant_gain", "a nonzero finite number", self.plant_gain)
        check_range("ref_time_constant_s", self.ref_time_constant_s, 0.0, lo_open=True, unit="s")
        check_range("q_time_constant_s", self.q_time_constant_s, 0.0, lo_open=True, unit="s")
        check_range(
            "release_time_constant_s", self.release_time_constant_s, 0.0, lo_open=True, unit="s"
        )
        if self.output_limit is not None:
            check_range("output_limit", self.output_limit, 0.0, lo_open=True)

    @classmethod
    def foot_torque(cls, k_e: float, dt: float, **kw: float) -> TwoDofParams:
        """Seed 001 section V-A: G_r = Q = 1/(0.04 s + 1) for foot torque, plant -k_e/s.

        Args:
            k_e: rotational stiffness of foot and rubber bush [N m/rad], > 0.
            dt: servo period [s].
            **kw: other fields (``release_time_constant_s``, ``output_limit``).
        """
        k = check_range("k_e", k_e, 0.0, lo_open=True, unit="N m/rad")
        return cls(dt=dt, plant_gain=-k, ref_time_constant_s=0.04, q_time_constant_s=0.04, **kw)

    @classmethod
    def force_distribution(cls, k_z: float, dt: float, **kw: float) -> TwoDofParams:
        """Seed 001 section V-A: G_r = Q = 1/(0.07 s + 1) for the vertical force distribution.

        Args:
            k_z: vertical stiffness of one foot (sole, bush) [N/m], > 0; the plant of eq. (33) is
                ``f2z - f1z = +k_z dz_b``.
            dt: servo period [s].
            **kw: other fields.
        """
        k = check_range("k_z", k_z, 0.0, lo_open=True, unit="N/m")
        return cls(dt=dt, plant_gain=k, ref_time_constant_s=0.07, q_time_constant_s=0.07, **kw)

    @property
    def a_r(self) -> float:
        """exp(-dt / T_r)."""
        return math.exp(-self.dt / self.ref_time_constant_s)

    @property
    def a_q(self) -> float:
        """exp(-dt / T_q)."""
        return math.exp(-self.dt / self.q_time_constant_s)

    @property
    def c_a(self) -> float:
        """Discrete C_A = (1 - a_q) / (g dt)."""
        return (1.0 - self.a_q) / (self.plant_gain * self.dt)

    @property
    def c_b(self) -> float:
        """Gain of the discrete C_B = c_b (z - a_q)/(z - 1), c_b = (1 - a_r)/(g dt)."""
        return (1.0 - self.a_r) / (self.plant_gain * self.dt)


class TwoDofTorqueController:
    """``u = TwoDof(y, y_ref)`` of seed 001 eq. (27) for one axis.

    Args:
        params: The :class:`TwoDofParams`.
    """

    def __init__(self, params: TwoDofParams) -> None:
        self.params = params
        self._release = math.exp(-params.dt / params.release_time_constant_s)
        self.reset()

    def reset(self) -> None:
        """Output and both integrators to zero."""
        self.u = 0.0
        self._ub = 0.0
        self._e_prev = 0.0

    def step(self, y: float, y_ref: float, *, active: bool = True) -> float:
        """One servo tick.

        Args:
            y: measured output (torque [N m] or force difference [N]).
            y_ref: its reference.
            active: ``False`` while the loop is open (foot not in contact): the integrators are
                cleared and the output decays to 0 with ``release_time_constant_s``.

        Returns:
            The displacement command u(k+1) (rotation [rad] or height [m]).
        """
        p = self.params
        yy = _finite("y", y)
        yr = _finite("y_ref", y_ref)
        if not active:
            self._ub = 0.0
            self._e_prev = 0.0
            self.u *= self._release
            return self.u
        e = yr - yy
        ub = self._ub + p.c_b * (e - p.a_q * self._e_prev)
        omega = -p.c_a * yy + ub
        u = self.u + p.dt * omega
        if p.output_limit is not None and abs(u) > p.output_limit:
            u = math.copysign(p.output_limit, u)
            ub = self._ub  # hold the integrator while saturated (anti-windup)
        self._ub, self._e_prev, self.u = ub, e, u
        return u
