"""The common interface of every passive walker: strides, simulations, gaits.

A concrete model (rimless wheel, simplest walker, compass gait, kneed walker) supplies a compiled
stride function and the map between its full state just after heel strike and the independent
*section coordinates* of that state (the state after an impact satisfies the impact's
constraints, e.g. both feet on the ground). Everything else — simulation, fixed points, Floquet
multipliers — is written once here.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from bipedlab._constants import GRAVITY
from bipedlab._errors import ParameterError, StateError
from bipedlab._params import check_range
from bipedlab.passive._integrate import FAILURE_REASONS
from bipedlab.passive._status import CODES, Status

#: default integrator tolerances (relative, absolute) for strides and for Jacobians
RTOL, ATOL = 1e-10, 1e-12
JAC_RTOL, JAC_ATOL = 1e-12, 1e-13

#: default budget of integrator steps (accepted or rejected) per stride. A gait's stride takes
#: 20 to 300 steps at the tolerances used here (rtol 1e-10 to 1e-12); 20 000 leaves a factor of
#: more than 60 for slow, far-from-gait strides and bounds a stride to ~0.1 s of computing.
MAX_STEPS_PER_STRIDE = 20_000
#: default wall-clock budget per stride [s]; a backstop behind the step budget (a stride within
#: the step budget takes < 0.2 s even on a loaded 2-core machine)
WALL_BUDGET_PER_STRIDE = 5.0
#: initial states are accepted with |angle| <= MAX_ANGLE [rad] (a full turn either way) ...
MAX_ANGLE = math.pi
#: ... and |rate| <= MAX_RATE_FACTOR * sqrt(g / l) (l: leg length; 1 in the simplest walker's
#: units). Walking gaits have rates below ~3 sqrt(g/l); a rate of 100 sqrt(g/l) is a kinetic
#: energy of 5000 m g l, two orders of magnitude beyond anything that can walk, and keeps every
#: stride within the step budget.
MAX_RATE_FACTOR = 100.0


@dataclass(frozen=True)
class StrideResult:
    """One stride from a state just after heel strike to the next heel strike.

    Attributes:
        status: How the stride ended.
        state: State just after the next heel strike (legs relabelled), or where it stopped.
        period: Duration of the stride, in the model's time unit.
        step_length: Distance along the slope between successive contact points, in the model's
            length unit.
        scuffs: Swing-foot passes through the ground at mid-swing (ignored, not heel strikes).
        t_knee: Time of knee strike (kneed walker), or ``None``.
        times, states: Recorded trajectory (accepted integrator steps and event points, states
            in the pre-relabelling leg numbering), when asked for.
        n_steps: Integrator steps taken (accepted or rejected).
        reason: Why the integration failed (``INTEGRATION_FAILED``), else ``""``.
    """

    status: Status
    state: np.ndarray
    period: float
    step_length: float
    scuffs: int = 0
    t_knee: float | None = None
    times: np.ndarray | None = None
    states: np.ndarray | None = None
    n_steps: int = 0
    reason: str = ""

    @property
    def message(self) -> str:
        """What the status means (with the reason of a failed integration)."""
        return f"{self.status.message}: {self.reason}" if self.reason else self.status.message


@dataclass(frozen=True)
class SimulationResult:
    """A run of strides.

    The status and the stride count always agree: ``WALKING`` if and only if every requested
    stride completed; otherwise the status is how the first failing stride ended.

    Attributes:
        status: Status of the last stride (``WALKING`` if all strides completed).
        strides_completed: Number of heel strikes.
        final_state: State after the last completed heel strike, or where the failing stride
            stopped (if that state is finite).
        states: State after each heel strike, shape ``(strides_completed + 1, n)`` including the
            initial state; ``(0, n)`` when run with ``record=False``.
        periods, step_lengths: Per completed stride (each period > 0); empty with
            ``record=False``.
        time_of_failure: Time since the start when a failing stride ended, else ``None``.
        message: What the status means (with the reason of a failed integration).
        total_time: Sum of the completed strides' periods.
        total_distance: Sum of the completed strides' step lengths.
    """

    status: Status
    strides_completed: int
    final_state: np.ndarray
    states: np.ndarray
    periods: np.ndarray
    step_lengths: np.ndarray
    time_of_failure: float | None
    message: str
    total_time: float = 0.0
    total_distance: float = 0.0

    @property
    def mean_period(self) -> float | None:
        """Mean period of the completed strides (``None`` if none completed)."""
        return self.total_time / self.strides_completed if self.strides_completed else None

    @property
    def mean_step_length(self) -> float | None:
        """Mean step length of the completed strides (``None`` if none completed)."""
        n = self.strides_completed
        return self.total_distance / n if n else None


@dataclass(frozen=True)
class Gait:
    """A period-1 gait (fixed point of the stride map).

    Attributes:
        model: The model's name.
        slope: Slope angle [rad].
        state: State just after heel strike on the limit cycle.
        section: Its section coordinates.
        period: Stride period (model time unit).
        step_length: Step length (model length unit).
        speed: ``step_length / period``.
        multipliers: All Floquet multipliers (complex), sorted by decreasing modulus; those of
            the constrained directions are exactly 0.
        stable: Whether every multiplier has modulus < 1.
        jacobian: Jacobian of the stride map in section coordinates.
        residual: ``|P(x*) - x*|`` at the returned state.
        newton_iterations: Iterations used.
    """

    model: str
    slope: float
    state: np.ndarray
    section: np.ndarray
    period: float
    step_length: float
    speed: float
    multipliers: np.ndarray
    stable: bool
    jacobian: np.ndarray
    residual: float
    newton_iterations: int


@dataclass(frozen=True)
class GaitSearchFailure:
    """The result of a gait search that found no gait (Newton did not converge, or a stride
    from an iterate failed): a result with the reason, not an exception.

    Attributes:
        model: The model's name.
        slope: Slope angle [rad].
        reason: Why no gait was found.
        last_section: The last Newton iterate (section coordinates).
    """

    model: str
    slope: float
    reason: str
    last_section: np.ndarray


#: deprecated alias of :class:`GaitSearchFailure` (the old name read like an exception)
GaitNotFound = GaitSearchFailure


class PassiveModel:
    """Base class of the passive walkers.

    Subclasses set the class attributes, the parameter vector ``_p`` and implement
    :meth:`_stride_fn`, :meth:`to_state`,
    :meth:`to_section`, :meth:`energy` and :meth:`points`.
    """

    #: short model kind (``"compass"``)
    kind: ClassVar[str] = ""
    #: names of the full state's entries
    state_names: ClassVar[tuple[str, ...]] = ()
    #: names of the section coordinates
    section_names: ClassVar[tuple[str, ...]] = ()
    #: time and length units of results
    time_unit: ClassVar[str] = "s"
    length_unit: ClassVar[str] = "m"
    #: maximum duration of one stride before TIMEOUT, in the model's time unit
    stride_time_limit: ClassVar[float] = 10.0
    #: default budgets per stride (overridable per call): integrator steps, wall-clock seconds
    max_steps_per_stride: ClassVar[int] = MAX_STEPS_PER_STRIDE
    wall_budget_per_stride: ClassVar[float] = WALL_BUDGET_PER_STRIDE

    def __init__(self, params: Any, *, name: str | None = None) -> None:
        self.params = params
        self.name = name or self.kind

    # --- parameters -------------------------------------------------------------------------
    @property
    def slope(self) -> float:
        return float(self.params.slope)

    def with_slope(self, slope: float) -> PassiveModel:
        """The same model on another slope [rad]."""
        return self.with_params(slope=slope)

    def with_params(self, **changes: Any) -> PassiveModel:
        """The same model with some parameters changed (names as in the parameter class)."""
        from bipedlab._params import replace

        return type(self)(replace(self.params, **changes), name=self.name)

    def param_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self.params)

    # --- to implement -----------------------------------------------------------------------
    def _stride_fn(self, y0, p, rtol, atol, t_max, max_steps, deadline, rec_t, rec_y) -> tuple:
        """The model's compiled stride: returns (code, state, t, step, scuffs, rows, t_knee,
        steps, integrator status)."""
        raise NotImplementedError

    def rate_scale(self) -> float:
        """``sqrt(g / l)`` in the model's rate unit (l: leg length), the scale of the initial
        rates accepted by :meth:`check_physical_state`."""
        raise NotImplementedError

    def to_state(self, section: np.ndarray) -> np.ndarray:
        """Full post-heel-strike state from section coordinates."""
        raise NotImplementedError

    def to_section(self, state: np.ndarray) -> np.ndarray:
        """Section coordinates of a post-heel-strike state."""
        raise NotImplementedError

    def energy(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and potential energy of states (rows), in the model's energy unit."""
        raise NotImplementedError

    def points(self, state: np.ndarray) -> dict[str, np.ndarray]:
        """World positions (x, y) of the walker's landmarks, stance contact at the origin."""
        raise NotImplementedError

    def default_guess(self) -> np.ndarray:
        """Section coordinates near a known gait of this model (for :meth:`find_gait`)."""
        raise NotImplementedError

    # --- strides ----------------------------------------------------------------------------
    def check_state(self, state: Any, *, name: str = "state") -> np.ndarray:
        """A validated copy of a full state vector (right length, finite)."""
        try:
            x = np.array(state, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise StateError(
                name, f"{len(self.state_names)} numbers {self.state_names}", state
            ) from None
        if x.shape[0] != len(self.state_names) or not np.all(np.isfinite(x)):
            raise StateError(
                name, f"{len(self.state_names)} finite numbers {self.state_names}", state
            )
        return x

    def state_bounds(self) -> np.ndarray:
        """Largest accepted |value| of each state entry: :data:`MAX_ANGLE` for the angles (the
        first half of every model's state), ``MAX_RATE_FACTOR * sqrt(g/l)`` for the rates."""
        n = len(self.state_names)
        rate = MAX_RATE_FACTOR * self.rate_scale()
        return np.array([MAX_ANGLE] * (n // 2) + [rate] * (n - n // 2))

    def check_physical_state(self, state: Any, *, name: str = "state") -> np.ndarray:
        """:meth:`check_state`, and every entry within :meth:`state_bounds` (a state beyond
        them is not a walker's state: rejected before integrating)."""
        bounds = self.__dict__.get("_bounds")
        if bounds is None:
            bounds = self.__dict__["_bounds"] = self.state_bounds()
        try:
            x = np.array(state, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            x = None
        if x is not None and x.shape == bounds.shape and (np.abs(x) <= bounds).all():
            return x  # the fast path: right length, finite, within the bounds
        x = self.check_state(state, name=name)
        bad = np.abs(x) > bounds
        if bad.any():
            i = int(np.argmax(bad))
            unit = "rad" if i < len(x) // 2 else f"rad/{self.time_unit}"
            raise StateError(
                name,
                f"|{self.state_names[i]}| <= {bounds[i]:.6g} {unit} (angles within pi, rates "
                f"within {MAX_RATE_FACTOR:g} sqrt(g/l))",
                [float(v) for v in x],
            )
        return x

    def stride(
        self,
        state: Any,
        *,
        rtol: float = RTOL,
        atol: float = ATOL,
        record: bool = False,
        max_steps: int | None = None,
        wall_budget: float | None = None,
    ) -> StrideResult:
        """Integrate one stride from a state just after heel strike.

        Args:
            state: Full state (see :attr:`state_names`), within :meth:`state_bounds`.
            rtol: Relative tolerance of the integrator.
            atol: Absolute tolerance of the integrator.
            record: Keep the trajectory (accepted steps and events).
            max_steps: Budget of integrator steps (default :attr:`max_steps_per_stride`).
            wall_budget: Wall-clock budget [s] (default :attr:`wall_budget_per_stride`).
        """
        y0 = self.check_physical_state(state)
        check_range("rtol", rtol, 1e-14, 1e-2)
        check_range("atol", atol, 1e-16, 1e-2)
        steps, wall = self._budgets(max_steps, wall_budget)
        return self._stride(y0, rtol, atol, record, steps, wall)

    def _budgets(self, max_steps: int | None, wall_budget: float | None) -> tuple[int, float]:
        from bipedlab._params import check_int

        if max_steps is None and wall_budget is None:
            return self.max_steps_per_stride, self.wall_budget_per_stride
        steps = self.max_steps_per_stride if max_steps is None else max_steps
        wall = self.wall_budget_per_stride if wall_budget is None else wall_budget
        steps = check_int("max_steps", steps, 1, 10**9)
        wall = check_range("wall_budget", wall, 0.0, lo_open=True, unit="s")
        return steps, wall

    def _no_rows(self) -> np.ndarray:
        rows = self.__dict__.get("_no_rows_y")
        if rows is None:
            rows = self.__dict__["_no_rows_y"] = np.empty((0, len(self.state_names)))
        return rows

    def _raw_stride(
        self,
        y0: np.ndarray,
        rtol: float,
        atol: float,
        max_steps: int,
        wall_budget: float,
        rec_t: np.ndarray,
        rec_y: np.ndarray,
    ) -> tuple:
        """One stride from a checked state, within the budgets: ``(status, state, period, step,
        scuffs, recorded rows, t_knee, steps, reason)``; a completed stride always has a
        positive period and a finite state (else it is ``INTEGRATION_FAILED`` with the reason)."""
        deadline = time.perf_counter() + wall_budget
        try:
            out = self._stride_fn(
                y0,
                self._p,
                rtol,
                atol,
                self.stride_time_limit,
                max_steps,
                deadline,
                rec_t,
                rec_y,
            )
        except ZeroDivisionError:
            reason = "division by zero in the compiled dynamics (singular mass matrix)"
            return Status.INTEGRATION_FAILED, y0.copy(), 0.0, 0.0, 0, 0, -1.0, 0, reason
        code, y1, t_end, step, scuffs, rec_n, t_knee, n_steps, integ = out
        status = CODES[code]
        reason = ""
        if status is Status.INTEGRATION_FAILED:
            reason = FAILURE_REASONS.get(integ, "integrator failure")
        elif status is Status.WALKING and not (t_end > 0.0 and math.isfinite(t_end)):
            status, reason = Status.INTEGRATION_FAILED, f"non-positive stride period {t_end!r}"
        if not np.isfinite(y1).all():
            status, reason = Status.INTEGRATION_FAILED, "non-finite state at the end of the stride"
        return status, y1, t_end, step, scuffs, rec_n, t_knee, n_steps, reason

    def _stride(
        self,
        y0: np.ndarray,
        rtol: float,
        atol: float,
        record: bool = False,
        max_steps: int = MAX_STEPS_PER_STRIDE,
        wall_budget: float = WALL_BUDGET_PER_STRIDE,
    ) -> StrideResult:
        """One stride from a checked state, within the budgets, as a :class:`StrideResult`."""
        if record:
            rec_t = np.empty(20000)
            rec_y = np.empty((20000, len(self.state_names)))
        else:
            rec_t, rec_y = _NO_ROWS, self._no_rows()
        status, y1, t_end, step, scuffs, rec_n, t_knee, n_steps, reason = self._raw_stride(
            y0, rtol, atol, max_steps, wall_budget, rec_t, rec_y
        )
        return StrideResult(
            status=status,
            state=y1,
            period=float(t_end),
            step_length=float(step),
            scuffs=int(scuffs),
            t_knee=float(t_knee) if t_knee >= 0 else None,
            times=rec_t[:rec_n].copy() if record else None,
            states=rec_y[:rec_n].copy() if record else None,
            n_steps=int(n_steps),
            reason=reason,
        )

    def stride_map(
        self, section: np.ndarray, *, rtol: float = RTOL, atol: float = ATOL
    ) -> tuple[Status, np.ndarray, StrideResult]:
        """The stride (Poincaré) map in section coordinates (default budgets; no physical-range
        check, so that Newton iterates and basin cells far out end as failed strides)."""
        x = self.check_state(self.to_state(section))
        res = self._stride(
            x, rtol, atol, False, self.max_steps_per_stride, self.wall_budget_per_stride
        )
        return res.status, self.to_section(res.state), res

    def simulate(
        self,
        state: Any = None,
        *,
        strides: int = 10,
        rtol: float = RTOL,
        atol: float = ATOL,
        max_steps: int | None = None,
        wall_budget: float | None = None,
        record: bool = True,
        progress: Callable[[int], None] | None = None,
    ) -> SimulationResult:
        """Run strides from ``state`` (default: this model's gait) until one fails or ``strides``.

        Every stride is bounded by ``max_steps`` integrator steps and ``wall_budget`` seconds; a
        stride that exceeds them ends the run with ``STEP_BUDGET_EXCEEDED`` /
        ``WALL_BUDGET_EXCEEDED``.

        Args:
            state: Full state just after heel strike, within :meth:`state_bounds` (else a
                :class:`~bipedlab.StateError` naming ``state``); ``None`` finds the gait first.
            strides: Number of strides, >= 1.
            rtol, atol: Integrator tolerances.
            max_steps: Integrator steps per stride (default :attr:`max_steps_per_stride`).
            wall_budget: Wall-clock seconds per stride (default :attr:`wall_budget_per_stride`).
            record: Keep the state, period and step length of every stride (memory grows with
                ``strides``); ``False`` keeps only the final state and the totals.
            progress: Called with the number of completed strides, at most ~10 times a second
                and once at the end.
        """
        from bipedlab._params import check_int

        n = check_int("strides", strides, 1, 10_000_000)
        check_range("rtol", rtol, 1e-14, 1e-2)
        check_range("atol", atol, 1e-16, 1e-2)
        steps_budget, wall = self._budgets(max_steps, wall_budget)
        if state is None:
            gait = self.find_gait()
            if isinstance(gait, GaitSearchFailure):
                raise ParameterError(
                    "state", "a state (no default gait was found)", None, hint=gait.reason
                )
            state = gait.state
        x = self.check_physical_state(state)
        dim = len(self.state_names)
        rec = _Rows(dim + 2) if record else None
        if rec is not None:
            rec.append(x, math.nan, math.nan)
        status = Status.WALKING
        message = status.message
        t_total = 0.0
        distance = 0.0
        fail_t = None
        done = 0
        last_report = time.perf_counter()
        no_t, no_y = _NO_ROWS, self._no_rows()
        for _ in range(n):
            st, y1, period, step, *_, reason = self._raw_stride(
                x, rtol, atol, steps_budget, wall, no_t, no_y
            )
            if st is not Status.WALKING:
                status = st
                message = f"{st.message}: {reason}" if reason else st.message
                fail_t = t_total + max(float(period), 0.0)
                if np.isfinite(y1).all():
                    x = y1
                break
            t_total += period
            distance += step
            x = y1
            done += 1
            if rec is not None:
                rec.append(x, period, step)
            if progress is not None and time.perf_counter() - last_report > 0.1:
                progress(done)
                last_report = time.perf_counter()
        if progress is not None:
            progress(done)
        table = rec.array() if rec is not None else np.empty((0, dim + 2))
        return SimulationResult(
            status=status,
            strides_completed=done,
            final_state=np.array(x),
            states=table[:, :dim].copy(),
            periods=table[1:, dim].copy(),
            step_lengths=table[1:, dim + 1].copy(),
            time_of_failure=fail_t,
            message=message,
            total_time=float(t_total),
            total_distance=float(distance),
        )

    # --- gait analysis ----------------------------------------------------------------------
    def stride_jacobian(self, section: np.ndarray, *, eps: float = 1e-6) -> np.ndarray:
        """Jacobian of the stride map in section coordinates by central differences.

        Integrated at rtol 1e-12 so that the integrator's noise (~1e-12) over the step ``eps``
        contributes ~1e-6 relative error, below the O(eps^2) truncation error's ~1e-12 scale
        times the map's curvature.
        """
        z = np.asarray(section, dtype=float)
        n = z.size
        J = np.empty((n, n))
        for j in range(n):
            h = eps * max(1.0, abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += h
            zm[j] -= h
            sp_, fp, _ = self.stride_map(zp, rtol=JAC_RTOL, atol=JAC_ATOL)
            sm_, fm, _ = self.stride_map(zm, rtol=JAC_RTOL, atol=JAC_ATOL)
            if not (sp_.ok and sm_.ok):
                raise _StrideFailed(
                    f"stride failed ({sp_.value}/{sm_.value}) while differentiating"
                )
            J[:, j] = (fp - fm) / (2 * h)
        return J

    def find_gait(
        self, guess: Any = None, *, tol: float = 1e-11, max_iter: int = 30
    ) -> Gait | GaitSearchFailure:
        """Period-1 gait by Newton's method on the stride map in section coordinates.

        Args:
            guess: Section coordinates (or a full state) near the gait; default
                :meth:`default_guess`.
            tol: Convergence tolerance on the Newton step and residual.
            max_iter: Iteration limit.

        Returns:
            A :class:`Gait`, or :class:`GaitSearchFailure` with the reason.
        """
        if guess is None:
            first = self._newton(np.asarray(self.default_guess(), dtype=float), tol, max_iter)
            if isinstance(first, Gait):
                return first
            for cand in self.guess_candidates():
                # a few strides from each candidate; Newton from where a surviving walker is
                z = np.asarray(cand, dtype=float)
                ok = True
                for _ in range(15):
                    st, z, _ = self.stride_map(z)
                    if not st.ok:
                        ok = False
                        break
                if ok:
                    g = self._newton(z, tol, max_iter)
                    if isinstance(g, Gait):
                        return g
            return first
        return self._newton(self._as_section(guess), tol, max_iter)

    def guess_candidates(self) -> list[np.ndarray]:
        """Section coordinates tried (by simulation, then Newton) when the default guess fails."""
        return []

    def _newton(self, z: np.ndarray, tol: float, max_iter: int) -> Gait | GaitSearchFailure:
        n_it = 0
        try:
            for n_it in range(1, max_iter + 1):  # noqa: B007 - n_it is reported after the loop
                st, fz, _ = self.stride_map(z, rtol=JAC_RTOL, atol=JAC_ATOL)
                if not st.ok:
                    return GaitSearchFailure(
                        self.name, self.slope, f"stride from the iterate ended: {st.value}", z
                    )
                r = fz - z
                J = self.stride_jacobian(z)
                A = J - np.eye(z.size)
                try:
                    dz = np.linalg.solve(A, -r)
                except np.linalg.LinAlgError:
                    return GaitSearchFailure(self.name, self.slope, "singular Newton matrix", z)
                # damp steps that leave the domain where strides succeed
                lam = 1.0
                for _ in range(12):
                    st2, _, _ = self.stride_map(z + lam * dz, rtol=JAC_RTOL, atol=JAC_ATOL)
                    if st2.ok:
                        break
                    lam *= 0.5
                z = z + lam * dz
                if np.max(np.abs(lam * dz)) < tol and np.max(np.abs(r)) < 1e3 * tol:
                    break
            else:
                return GaitSearchFailure(
                    self.name, self.slope, f"Newton did not converge in {max_iter} iterations", z
                )
        except _StrideFailed as exc:
            return GaitSearchFailure(self.name, self.slope, str(exc), z)
        return self._gait_at(z, n_it)

    def _gait_at(self, z: np.ndarray, n_it: int) -> Gait | GaitSearchFailure:
        st, fz, res = self.stride_map(z, rtol=JAC_RTOL, atol=JAC_ATOL)
        if not st.ok:
            return GaitSearchFailure(
                self.name, self.slope, f"stride at the solution ended: {st.value}", z
            )
        try:
            J = self.stride_jacobian(z)
        except _StrideFailed as exc:
            return GaitSearchFailure(self.name, self.slope, str(exc), z)
        mult = self.multipliers_from_jacobian(J)
        return Gait(
            model=self.name,
            slope=self.slope,
            state=self.to_state(z),
            section=z,
            period=res.period,
            step_length=res.step_length,
            speed=res.step_length / res.period,
            multipliers=mult,
            stable=bool(np.max(np.abs(mult)) < 1.0),
            jacobian=J,
            residual=float(np.max(np.abs(fz - z))),
            newton_iterations=n_it,
        )

    def multipliers_from_jacobian(self, J: np.ndarray) -> np.ndarray:
        """All Floquet multipliers: the section Jacobian's eigenvalues plus exact zeros for the
        directions removed by the impact constraints, sorted by decreasing modulus."""
        ev = np.linalg.eigvals(J).astype(complex)
        n_zero = len(self.state_names) - len(self.section_names)
        ev = np.concatenate([ev, np.zeros(n_zero, dtype=complex)])
        return ev[np.argsort(-np.abs(ev), kind="stable")]

    def _as_section(self, guess: Any) -> np.ndarray:
        if guess is None:
            return np.asarray(self.default_guess(), dtype=float)
        g = np.asarray(guess, dtype=float).reshape(-1)
        if g.size == len(self.state_names):
            return self.to_section(self.check_state(g))
        if g.size == len(self.section_names) and np.all(np.isfinite(g)):
            return g
        raise StateError(
            "guess",
            f"{len(self.section_names)} section coordinates {self.section_names} or a full state "
            f"{self.state_names}",
            guess,
        )

    # --- energy helpers ---------------------------------------------------------------------
    def total_energy(self, states: np.ndarray) -> np.ndarray:
        T, V = self.energy(np.atleast_2d(states))
        return T + V

    def describe(self) -> dict[str, Any]:
        return {
            "model": self.name,
            "kind": self.kind,
            "params": self.param_dict(),
            "state_names": list(self.state_names),
            "time_unit": self.time_unit,
            "length_unit": self.length_unit,
        }


_NO_ROWS = np.empty(0)  # recording buffer of a stride that records nothing (never written)


class _StrideFailed(Exception):
    pass


class _Rows:
    """A growing float table (amortised doubling): a few bytes per row, not a Python object."""

    def __init__(self, width: int) -> None:
        self._a = np.empty((64, width))
        self._n = 0

    def append(self, state: np.ndarray, period: float, step: float) -> None:
        """Add a row ``(state..., period, step)``."""
        if self._n == self._a.shape[0]:
            self._a = np.concatenate([self._a, np.empty_like(self._a)])
        row = self._a[self._n]
        row[:-2] = state
        row[-2] = period
        row[-1] = step
        self._n += 1

    def array(self) -> np.ndarray:
        return self._a[: self._n]


#: standard gravity [m/s^2], the default ``g`` of every dimensional passive model (one definition)
STANDARD_GRAVITY = GRAVITY
#: physical parameter bounds shared by the models: masses [kg], lengths [m], gravity [m/s^2]
MAX_MASS = 1e6
MAX_LENGTH = 1e3
MAX_GRAVITY = 1e3
#: largest ratio between two masses of one walker: beyond ~1e16 the mass matrix is singular in
#: double precision (a compass gait with m_h = 1e18 kg, m = 5 kg divided by zero); 1e6 keeps its
#: condition number below ~1e6, and a walker with a hip a million times heavier than its legs is
#: the simplest walker (use that model)
MAX_MASS_RATIO = 1e6


def mass_ratio_field(name: str, heavy: float, light: float) -> None:
    """Check that two masses of one walker are within :data:`MAX_MASS_RATIO` of each other."""
    if light > 0.0 and heavy > 0.0:
        ratio = max(heavy / light, light / heavy)
        check_range(name, ratio, 1.0, MAX_MASS_RATIO)


def slope_field(value: float) -> float:
    """Check a slope angle [rad] in [0, pi/2)."""
    return check_range("slope", value, 0.0, math.pi / 2, hi_open=True, unit="rad")


__all__ = [
    "Gait",
    "GaitNotFound",
    "GaitSearchFailure",
    "PassiveModel",
    "SimulationResult",
    "StrideResult",
    "field",
]
