"""Contact events from force traces: touchdown, lift-off, bounces, airborne phases, peaks.

Pure numpy, no simulator: shared by the landing (seed 000) and running (seed 001)
experiments. The definitions are those of the "Second pass: definitions" sections of
docs/landing_experiment.md and docs/running.md, committed before the reruns; in short:

* a foot is *in contact* while its true normal force is at or above ``threshold_N`` (3 % of
  the weight); a *break* is a run of samples below it lasting at least ``min_break_s``;
* *touchdown*: the first contact sample after the foot's actual lift-off (a break that starts
  at or after the planned lift-off, or the one the foot is already in there);
* *impact peak*: the first force maximum within ``impact_window_s`` (50 ms) of touchdown, i.e.
  the running maximum since touchdown at the first sample where the force has fallen
  ``prominence_N`` below it; the window's maximum if it never does (``spike = False``);
* *weight-acceptance peak*: the maximum over ``weight_acceptance_window_s`` (0.15 s);
* *bounce*: a break that starts and ends (contact made again) between touchdown and the
  next planned lift-off;
* *airborne phase*: both feet below the threshold for at least ``min_break_s``; per designed
  flight the *flight* is the phase overlapping it most, any other one in its step window is
  an *extra* phase, and a step has *one flight* when no extra phase lasts
  ``support_airborne_limit_s`` (30 ms) or more.

Sample conventions: indices are sample numbers of the series; intervals ``(k0, k1)`` are half
open (``k1`` is the first sample after). Force traces must be finite: a NaN force is a broken
record, never silently a contact or a break, and raises :class:`~bipedlab.ParameterError`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab._params import check_int, check_range

__all__ = [
    "AirbornePhase",
    "ContactOptions",
    "ImpactPeak",
    "Landing",
    "StepEvents",
    "StepWindow",
    "airborne_phases",
    "bounces",
    "contact_runs",
    "impact_peak",
    "landing",
    "landing_summary",
    "landing_touchdown",
    "running_steps",
    "step_summary",
    "step_windows",
    "weight_acceptance_peak",
]

#: Contact threshold as a fraction of the weight (both second-pass definitions).
CONTACT_FRACTION = 0.03


@dataclass(frozen=True)
class ContactOptions:
    """Thresholds and windows of the contact events.

    Fields:
        dt: sample period [s], > 0.
        threshold_N: contact threshold on the true normal force [N], > 0 (3 % of the weight).
        prominence_N: fall below the running maximum that ends the impact-peak search [N],
            > 0 (3 % of the weight).
        min_break_s: shortest break (bounce, airborne phase, lift-off) that counts [s], >= 0
            (10 ms: two 5 ms samples; shorter is contact-solver chatter and below the FSR
            filter's 10 ms time constant). Converted to at least one sample.
        impact_window_s: the impact peak lies within this after touchdown [s], > 0 (50 ms).
        weight_acceptance_window_s: window of the weight-acceptance peak [s], > 0 (0.15 s,
            seed 000's double support).
        support_airborne_limit_s: an extra airborne phase this long or longer fails the step's
            one-flight test [s], > 0 (30 ms).
    """

    dt: float
    threshold_N: float
    prominence_N: float
    min_break_s: float = 0.010
    impact_window_s: float = 0.050
    weight_acceptance_window_s: float = 0.150
    support_airborne_limit_s: float = 0.030

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, lo_open=True, unit="s")
        check_range("threshold_N", self.threshold_N, 0.0, lo_open=True, unit="N")
        check_range("prominence_N", self.prominence_N, 0.0, lo_open=True, unit="N")
        check_range("min_break_s", self.min_break_s, 0.0, unit="s")
        check_range("impact_window_s", self.impact_window_s, 0.0, lo_open=True, unit="s")
        check_range(
            "weight_acceptance_window_s",
            self.weight_acceptance_window_s,
            0.0,
            lo_open=True,
            unit="s",
        )
        check_range(
            "support_airborne_limit_s", self.support_airborne_limit_s, 0.0, lo_open=True, unit="s"
        )

    @classmethod
    def from_weight(cls, weight_N: float, dt: float, **changes: float) -> ContactOptions:
        """The second-pass options for a robot of weight ``weight_N`` [N] sampled every ``dt``
        [s]: threshold and prominence 3 % of the weight, the other fields as defaulted;
        ``changes`` override any field."""
        w = check_range("weight_N", weight_N, 0.0, lo_open=True, unit="N")
        kw: dict[str, float] = {
            "threshold_N": CONTACT_FRACTION * w,
            "prominence_N": CONTACT_FRACTION * w,
        }
        kw.update(changes)
        return cls(dt=dt, **kw)

    def samples(self, seconds: float) -> int:
        """A duration in whole samples (rounded, at least 1)."""
        return max(1, int(round(seconds / self.dt)))


# ----------------------------------------------------------------------------- input checks


def _force(name: str, x: object, ndim: int = 1) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, f"a {ndim}-D array of forces [N]", x) from None
    if a.ndim != ndim or a.shape[0] < 1 or (ndim == 2 and a.shape[1] < 1):
        want = "a non-empty 1-D array" if ndim == 1 else "a non-empty 2-D array (samples, feet)"
        raise ParameterError(name, f"{want} of forces [N]", f"shape {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.flatnonzero(~np.isfinite(a.reshape(len(a), -1)).all(axis=1))[0])
        raise ParameterError(name, "finite forces [N]", f"non-finite at sample {bad}")
    return a


def _index(name: str, k: object, n: int) -> int:
    return check_int(name, k, 0, n - 1)


def contact_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of ``True`` in a boolean series as half-open ``(start, end)`` pairs."""
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    edges = np.flatnonzero(np.diff(np.r_[0, m, 0]))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


# ----------------------------------------------------------------------------- peaks


@dataclass(frozen=True)
class ImpactPeak:
    """The impact peak of one touchdown.

    Fields:
        value_N: the peak force [N].
        k: its sample.
        delay_s: its time after touchdown [s].
        spike: whether the force fell ``prominence_N`` below it within the impact window (a
            spike); ``False``: no such fall, ``value_N`` is the window's maximum.
    """

    value_N: float
    k: int
    delay_s: float
    spike: bool


def impact_peak(force: np.ndarray, k0: int, opts: ContactOptions) -> ImpactPeak:
    """The first force maximum within ``opts.impact_window_s`` of touchdown sample ``k0``.

    Over samples ``k0 .. k0 + n`` (``n`` = the window in samples; cut at the end of the
    record), the running maximum of ``force`` since ``k0`` at the first sample where the force
    is at least ``opts.prominence_N`` below it; if there is none, the maximum over the window.

    Args:
        force: force of the landing foot (N,) [N] (measured, or true for the diagnostic).
        k0: touchdown sample.
        opts: thresholds and windows.

    Returns:
        The peak, its sample, its delay after ``k0`` and whether it was a spike.

    Raises:
        ParameterError: ``force`` not a finite 1-D array, ``k0`` not a sample of it.
    """
    f = _force("force", force)
    k0 = _index("k0", k0, len(f))
    w = f[k0 : min(len(f), k0 + opts.samples(opts.impact_window_s) + 1)]
    run_max = np.maximum.accumulate(w)
    fell = np.flatnonzero(run_max - w >= opts.prominence_N)
    spike = fell.size > 0
    end = int(fell[0]) if spike else len(w) - 1
    j = int(np.argmax(w[: end + 1]))  # first sample of the running maximum
    return ImpactPeak(float(w[j]), k0 + j, j * opts.dt, bool(spike))


def weight_acceptance_peak(force: np.ndarray, k0: int, opts: ContactOptions) -> float:
    """Maximum of ``force`` over the ``opts.weight_acceptance_window_s`` after ``k0`` [N].

    Samples ``k0 .. k0 + n - 1`` with ``n`` the window in samples (as the first pass's
    ``peak_force_N``), cut at the end of the record.

    Raises:
        ParameterError: ``force`` not a finite 1-D array, ``k0`` not a sample of it.
    """
    f = _force("force", force)
    k0 = _index("k0", k0, len(f))
    return float(np.max(f[k0 : k0 + opts.samples(opts.weight_acceptance_window_s)]))


# ----------------------------------------------------------------------------- landing


def landing_touchdown(
    force: np.ndarray, k_liftoff: int, k_next_liftoff: int, opts: ContactOptions
) -> tuple[int, int] | None:
    """Actual lift-off and touchdown of one planned step of one foot.

    The actual lift-off is the start of the first break (>= ``min_break_s`` below the
    threshold) that contains or follows the planned lift-off ``k_liftoff``; the touchdown is
    the first sample at or above the threshold after it.

    Args:
        force: true normal force of the foot (N,) [N].
        k_liftoff: planned lift-off sample (start of the swing).
        k_next_liftoff: the foot's next planned lift-off (end of the stance after the landing);
            may lie beyond the record.
        opts: thresholds.

    Returns:
        ``(lift-off, touchdown)`` samples, or ``None`` if the foot does not lift, or does not
        touch down, before ``k_next_liftoff`` and the end of the record (a missed landing).

    Raises:
        ParameterError: ``force`` not finite 1-D, ``k_liftoff`` not a sample,
            ``k_next_liftoff`` not after ``k_liftoff``.
    """
    f = _force("force", force)
    k_lo = _index("k_liftoff", k_liftoff, len(f))
    k_next = check_int("k_next_liftoff", k_next_liftoff, k_lo + 1)
    nb = opts.samples(opts.min_break_s)
    for a, b in contact_runs(f < opts.threshold_N):
        if b <= k_lo or b - a < nb:
            continue  # ended before the planned lift-off, or a dip
        if a >= k_next:
            return None
        if b >= len(f) or b >= k_next:
            return None  # still in the air at the end of the record / the next lift-off
        return a, b
    return None


def bounces(
    force: np.ndarray, k0: int, k_end: int, opts: ContactOptions
) -> tuple[int, list[tuple[int, int]], bool]:
    """Bounces of one landing: breaks made again between touchdown and planned lift-off.

    A bounce is a run of samples below ``opts.threshold_N`` lasting at least
    ``opts.min_break_s`` that starts after ``k0`` and ends (contact made again) before
    ``k_end``. A break still open at ``k_end`` is the lift-off; one still open at the end of
    the record is censored (not counted).

    Args:
        force: true normal force of the landing foot (N,) [N].
        k0: touchdown sample (in contact).
        k_end: next planned lift-off of the foot (exclusive end); may lie beyond the record.
        opts: thresholds.

    Returns:
        ``(count, breaks, complete)``: the number of bounces, their ``(start, end)`` samples
        (``end`` = re-contact), and whether the record covers the landing up to ``k_end``
        (``False``: the trace ends before ``k_end``; a break open at its end is censored).

    Raises:
        ParameterError: ``force`` not finite 1-D, ``k0`` not a contact sample, ``k_end`` not
            after ``k0``.
    """
    f = _force("force", force)
    k0 = _index("k0", k0, len(f))
    if f[k0] < opts.threshold_N:
        raise ParameterError(
            "k0", f"a touchdown sample (force >= {opts.threshold_N:g} N)", f"{f[k0]:g} N"
        )
    k_end = check_int("k_end", k_end, k0 + 1)
    stop = min(k_end, len(f))
    nb = opts.samples(opts.min_break_s)
    found = [
        (k0 + a, k0 + b)
        for a, b in contact_runs(f[k0:stop] < opts.threshold_N)
        if b - a >= nb and k0 + b < stop
    ]
    return len(found), found, k_end <= len(f)


@dataclass(frozen=True)
class Landing:
    """One landing of one foot (second-pass landing metrics).

    Fields:
        k_liftoff: actual lift-off sample.
        k0: touchdown sample (true contact).
        k_end: next planned lift-off (end of the bounce window; may lie beyond the record).
        impact: impact peak of the measured force.
        impact_true: impact peak of the true force (diagnostic).
        weight_acceptance_peak_N: weight-acceptance peak of the measured force [N].
        bounces: number of bounces.
        complete: whether the record covers the landing up to ``k_end``.
    """

    k_liftoff: int
    k0: int
    k_end: int
    impact: ImpactPeak
    impact_true: ImpactPeak
    weight_acceptance_peak_N: float
    bounces: int
    complete: bool


def landing(
    force_true: np.ndarray,
    force_measured: np.ndarray,
    k_liftoff: int,
    k_next_liftoff: int,
    opts: ContactOptions,
) -> Landing | None:
    """The landing of one planned step of one foot, or ``None`` for a missed landing.

    Args:
        force_true: true normal force of the foot (N,) [N] (touchdown, bounces).
        force_measured: measured force of the foot (N,) [N] (impact and weight-acceptance
            peaks; the filtered FSR sum for seed 000).
        k_liftoff: planned lift-off sample of the swing that ends in this landing.
        k_next_liftoff: the foot's next planned lift-off.
        opts: thresholds and windows.

    Raises:
        ParameterError: as :func:`landing_touchdown`; ``force_measured`` not finite 1-D or not
            as long as ``force_true``.
    """
    ft = _force("force_true", force_true)
    fm = _force("force_measured", force_measured)
    if len(fm) != len(ft):
        raise ParameterError("force_measured", f"{len(ft)} samples (as force_true)", len(fm))
    td = landing_touchdown(ft, k_liftoff, k_next_liftoff, opts)
    if td is None:
        return None
    lo, k0 = td
    n, _, complete = bounces(ft, k0, k_next_liftoff, opts)
    return Landing(
        lo,
        k0,
        int(k_next_liftoff),
        impact_peak(fm, k0, opts),
        impact_peak(ft, k0, opts),
        weight_acceptance_peak(fm, k0, opts),
        n,
        complete,
    )


def landing_summary(landings: Sequence[Landing | None], weight_N: float) -> dict[str, float]:
    """Run-level landing values of one seed (docs/landing_experiment.md, second pass).

    Args:
        landings: the counted planned landings of the run, ``None`` for a missed one.
        weight_N: the robot's weight [N], > 0.

    Returns:
        ``impact_peak_N`` (maximum over landings), ``impact_peak_over_weight``,
        ``impact_peak_true_N``, ``weight_acceptance_peak_N`` (maximum), ``bounces`` (total),
        ``landings`` (made), ``missed_landings``, ``bounce_fraction`` (landings with >= 1
        bounce / landings made) and ``spike_fraction``; peaks and fractions are NaN when no
        landing was made.
    """
    w = check_range("weight_N", weight_N, 0.0, lo_open=True, unit="N")
    made = [x for x in landings if x is not None]
    nan = math.nan
    if not made:
        peak = peak_true = wa = bf = sf = nan
    else:
        peak = max(x.impact.value_N for x in made)
        peak_true = max(x.impact_true.value_N for x in made)
        wa = max(x.weight_acceptance_peak_N for x in made)
        bf = sum(x.bounces > 0 for x in made) / len(made)
        sf = sum(x.impact.spike for x in made) / len(made)
    return {
        "impact_peak_N": float(peak),
        "impact_peak_over_weight": float(peak / w),
        "impact_peak_true_N": float(peak_true),
        "weight_acceptance_peak_N": float(wa),
        "bounces": float(sum(x.bounces for x in made)),
        "landings": float(len(made)),
        "missed_landings": float(len(landings) - len(made)),
        "bounce_fraction": float(bf),
        "spike_fraction": float(sf),
    }


# ----------------------------------------------------------------------------- running


@dataclass(frozen=True)
class AirbornePhase:
    """A whole-robot airborne phase.

    Fields:
        k0: first airborne sample.
        k1: first sample after it (the touchdown when not censored).
        duration_s: ``(k1 - k0) * dt`` [s]; a lower bound when censored.
        censored: the record begins or ends inside the phase.
    """

    k0: int
    k1: int
    duration_s: float
    censored: bool


def airborne_phases(force: np.ndarray, opts: ContactOptions) -> list[AirbornePhase]:
    """Runs of samples with every foot's true force below the threshold, >= ``min_break_s``.

    Args:
        force: true normal force per foot (N, feet) [N].
        opts: thresholds.

    Raises:
        ParameterError: ``force`` not a finite 2-D array.
    """
    f = _force("force", force, ndim=2)
    nb = opts.samples(opts.min_break_s)
    air = (f < opts.threshold_N).all(axis=1)
    return [
        AirbornePhase(a, b, (b - a) * opts.dt, a == 0 or b == len(f))
        for a, b in contact_runs(air)
        if b - a >= nb
    ]


@dataclass(frozen=True)
class StepWindow:
    """The window of one running step (designed flight i and the landing that ends it).

    Fields:
        k_begin: first sample (middle of the designed support before the flight).
        k_end: first sample after (middle of the designed support after it), cut at the end
            of the record.
        flight_k0: first sample of the designed flight.
        flight_k1: first sample after the designed flight.
    """

    k_begin: int
    k_end: int
    flight_k0: int
    flight_k1: int


def step_windows(
    designed_flight: np.ndarray, opts: ContactOptions, *, half_support_s: float = 0.15
) -> list[StepWindow]:
    """Step windows tiling the running window (docs/running.md, second pass).

    Boundaries: ``half_support_s`` before the first designed flight, the midpoints between
    consecutive designed flights, ``half_support_s`` after the last; cut to the record.
    The running window is ``[windows[0].k_begin, windows[-1].k_end)``.

    Args:
        designed_flight: per sample, whether the pattern phase in effect is FLIGHT (N,).
        opts: sample period.
        half_support_s: half the designed support [s], > 0 (0.15 s for 0.3 s supports).

    Returns:
        One window per designed flight in the record (empty if there is none).

    Raises:
        ParameterError: ``designed_flight`` not 1-D, ``half_support_s`` <= 0.
    """
    d = np.asarray(designed_flight)
    if d.ndim != 1:
        raise ParameterError("designed_flight", "a 1-D boolean array", f"shape {d.shape}")
    h = opts.samples(check_range("half_support_s", half_support_s, 0.0, lo_open=True, unit="s"))
    fl = contact_runs(d.astype(bool))
    if not fl:
        return []
    b = [max(0, fl[0][0] - h)]
    b += [(fl[i][1] + fl[i + 1][0]) // 2 for i in range(len(fl) - 1)]
    b.append(min(len(d), fl[-1][1] + h))
    return [StepWindow(b[i], b[i + 1], a, e) for i, (a, e) in enumerate(fl)]


@dataclass(frozen=True)
class StepEvents:
    """Contact events of one running step.

    Fields:
        window: the step's window.
        phases: airborne phases starting in the window.
        flight: the phase overlapping the designed flight most (if none overlaps, the
            longest), or ``None``.
        extra: the other phases in the window (airborne inside a support).
        one_flight: a flight and no extra phase >= ``support_airborne_limit_s``.
        flight_time_s: the flight's duration [s] (NaN without a flight).
        touchdown: the sample that ends the flight (``None`` without one, or if censored).
        landing_foot: the foot that touched down (column), or ``None``.
        impact: impact peak of the landing foot's measured force, or ``None``.
    """

    window: StepWindow
    phases: tuple[AirbornePhase, ...]
    flight: AirbornePhase | None
    extra: tuple[AirbornePhase, ...]
    one_flight: bool
    flight_time_s: float
    touchdown: int | None
    landing_foot: int | None
    impact: ImpactPeak | None


def running_steps(
    force_true: np.ndarray,
    force_measured: np.ndarray,
    designed_flight: np.ndarray,
    opts: ContactOptions,
    *,
    half_support_s: float = 0.15,
) -> list[StepEvents]:
    """Per-step airborne phases, flight time and impact peak of a run.

    Args:
        force_true: true normal force per foot (N, feet) [N].
        force_measured: measured vertical force per foot (N, feet) [N] (F/T sensors).
        designed_flight: per sample, whether the pattern phase in effect is FLIGHT (N,).
        opts: thresholds and windows.
        half_support_s: half the designed support [s].

    Returns:
        One entry per designed flight in the record, in time order.

    Raises:
        ParameterError: non-finite or mis-shaped forces, lengths that differ.
    """
    ft = _force("force_true", force_true, ndim=2)
    fm = _force("force_measured", force_measured, ndim=2)
    if fm.shape != ft.shape:
        raise ParameterError("force_measured", f"shape {ft.shape} (as force_true)", fm.shape)
    if np.shape(designed_flight) != (len(ft),):
        raise ParameterError(
            "designed_flight", f"{len(ft)} samples (as force_true)", np.shape(designed_flight)
        )
    phases = airborne_phases(ft, opts)
    limit = opts.samples(opts.support_airborne_limit_s)
    out = []
    for w in step_windows(designed_flight, opts, half_support_s=half_support_s):
        mine = tuple(p for p in phases if w.k_begin <= p.k0 < w.k_end)
        flight = None
        if mine:
            ov = [max(0, min(p.k1, w.flight_k1) - max(p.k0, w.flight_k0)) for p in mine]
            if max(ov) > 0:
                flight = mine[int(np.argmax(ov))]
            else:
                flight = mine[int(np.argmax([p.k1 - p.k0 for p in mine]))]
        extra = tuple(p for p in mine if p is not flight)
        one = flight is not None and all(p.k1 - p.k0 < limit for p in extra)
        td = foot = imp = None
        if flight is not None and flight.k1 < len(ft):
            td = flight.k1
            foot = int(np.argmax(ft[td]))  # the foot at or above the threshold (largest)
            imp = impact_peak(fm[:, foot], td, opts)
        out.append(
            StepEvents(
                w,
                mine,
                flight,
                extra,
                bool(one),
                math.nan if flight is None else flight.duration_s,
                td,
                foot,
                imp,
            )
        )
    return out


def step_summary(steps: Sequence[StepEvents], n_designed: int | None = None) -> dict[str, float]:
    """Run-level step values of one seed (docs/running.md, second pass).

    Args:
        steps: the steps of the run (:func:`running_steps`).
        n_designed: the designed flights of the whole pattern; steps beyond the record count
            as steps without a flight (default: ``len(steps)``).

    Returns:
        ``steps_designed``, ``steps_in_record``, ``one_flight_fraction`` (over the designed
        steps), ``airborne_phases_per_step`` (median over the steps in the record),
        ``flight_time_s_median``, ``impact_peak_N_median`` (over the steps that have them),
        ``extra_airborne_max_s`` (longest extra phase, 0 if none); NaN where undefined.
    """
    n = len(steps) if n_designed is None else check_int("n_designed", n_designed, len(steps))
    ft = [s.flight_time_s for s in steps if s.flight is not None]
    ip = [s.impact.value_N for s in steps if s.impact is not None]
    ex = [p.duration_s for s in steps for p in s.extra]

    def med(v: list[float]) -> float:
        return float(np.median(v)) if v else math.nan

    return {
        "steps_designed": float(n),
        "steps_in_record": float(len(steps)),
        "one_flight_fraction": sum(s.one_flight for s in steps) / n if n else math.nan,
        "airborne_phases_per_step": med([float(len(s.phases)) for s in steps]),
        "flight_time_s_median": med(ft),
        "impact_peak_N_median": med(ip),
        "extra_airborne_max_s": float(max(ex)) if ex else 0.0,
    }
