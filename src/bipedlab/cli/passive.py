"""``bipedlab passive ...``: gaits, simulations, continuation, basins and animations of passive
walkers. A thin layer over :mod:`bipedlab.passive`."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab._errors import ParameterError
from bipedlab.cli._args import (
    Progress,
    check_out_dir,
    finite,
    floats,
    int_in,
    nonempty,
    nonempty_path,
)

#: Most strides ``passive simulate`` accepts: a million strides of the kneed walker take about
#: 3 minutes on one core (0.17 ms a stride), shown with progress; the heel-strike states are
#: recorded only with ``--out`` (memory stays flat otherwise).
MAX_STRIDES = 1_000_000
#: Most strides ``passive animate`` accepts: an animation has at most 600 frames (24 s at 25 fps),
#: so longer walks would only be subsampled, while their recorded trajectory grows by ~0.1 MB a
#: stride.
MAX_ANIMATE_STRIDES = 100


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "passive",
        help="passive dynamic walkers (seed 002)",
        description="Passive dynamic walkers: gaits, stability, basins, animations.",
    )
    ps = p.add_subparsers(dest="passive_command", metavar="ACTION", parser_class=type(p))
    ps.required = True

    def model_args(q, *, state=False):
        q.add_argument("model", help="model name (see 'bipedlab passive models')")
        q.add_argument("--slope", type=float, default=None, help="slope angle [rad], in [0, pi/2)")
        q.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="NAME=VALUE",
            help="override a parameter (repeatable), e.g. --set m_h=12",
        )
        q.add_argument("--json", action="store_true", help="print one JSON object")
        q.add_argument(
            "--out", type=nonempty_path, default=None, help="write figures and data here"
        )

    q = ps.add_parser("models", help="list the named models and parameter sets")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=_models)

    q = ps.add_parser("gait", help="find the period-1 gait, its stability and figures")
    model_args(q)
    q.add_argument(
        "--guess", default=None, help="section coordinates or full state, comma separated"
    )
    q.set_defaults(func=_gait)

    q = ps.add_parser("simulate", help="simulate N strides from a state (default: the gait)")
    model_args(q)
    q.add_argument(
        "--state", default=None, help="full state just after heel strike, comma separated"
    )
    q.add_argument(
        "--strides",
        type=int,
        required=True,
        help=f"number of strides, 1 to {MAX_STRIDES} (progress shown on stderr for long runs)",
    )
    q.set_defaults(func=_simulate)

    q = ps.add_parser("continue", help="continue the gait in a parameter; detect period doubling")
    model_args(q)
    q.add_argument("--param", required=True, help="parameter to vary (e.g. slope)")
    q.add_argument("--from", dest="start", type=float, required=True)
    q.add_argument("--to", dest="stop", type=float, required=True)
    q.add_argument("--steps", type=int, default=40)
    q.add_argument("--guess", default=None, help="section coordinates at the start")
    q.set_defaults(func=_continue)

    q = ps.add_parser("basin", help="basin of attraction on a 2-D slice of initial conditions")
    model_args(q)
    q.add_argument("--axes", default=None, help="two section coordinates, e.g. th1,w1")
    q.add_argument("--x-range", default=None, help="A,B for the first axis")
    q.add_argument("--y-range", default=None, help="A,B for the second axis")
    q.add_argument("--n", type=int, default=60, help="grid points per axis")
    q.add_argument("--strides", type=int, default=20, help="strides per cell")
    q.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    q.add_argument(
        "--executor",
        choices=("local", "dask"),
        default="local",
        help="the sweep engine's executor (default: local process pool)",
    )
    q.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    q.set_defaults(func=_basin)

    q = ps.add_parser("animate", help="write an animation (GIF or MP4) of the gait")
    model_args(q)
    q.add_argument("--state", default=None, help="initial state (default: the gait)")
    q.add_argument(
        "--strides",
        type=int,
        default=6,
        help=f"strides to show, 1 to {MAX_ANIMATE_STRIDES} (default 6)",
    )
    q.add_argument("--format", choices=("gif", "mp4"), default="gif")
    q.set_defaults(func=_animate)


# --- helpers ----------------------------------------------------------------------------------


def _guess(text: str | None, model, name: str = "--guess") -> list[float] | None:
    """Section coordinates or a full state, checked for their count."""
    counts = tuple(sorted({len(model.section_names), len(model.state_names)}))
    return floats(text, name, count=counts)


def _state(text: str | None, model, name: str = "--state") -> list[float] | None:
    vals = floats(text, name, count=len(model.state_names))
    if vals is not None:
        model.check_physical_state(vals, name=name)
    return vals


def _out(args) -> None:
    """Check ``--out`` before any work starts."""
    if args.out is not None:
        check_out_dir(args.out)


def _overrides(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ParameterError("--set", "NAME=VALUE", item)
        k, v = item.split("=", 1)
        try:
            out[k.strip()] = int(v) if v.strip().lstrip("-").isdigit() else float(v)
        except ValueError:
            raise ParameterError(k.strip(), "a number", v) from None
    return out


def _model(args):
    from bipedlab.passive import get_model

    over = _overrides(args.set)
    if args.slope is not None:
        over["slope"] = args.slope
    return get_model(args.model, **over)


def _complex_list(values) -> list[list[float]]:
    return [[float(np.real(v)), float(np.imag(v))] for v in values]


def _gait_json(model, gait) -> dict[str, Any]:
    return {
        "model": model.name,
        "params": model.param_dict(),
        "slope_rad": model.slope,
        "state": {"names": list(model.state_names), "values": [float(v) for v in gait.state]},
        "period_s": gait.period,
        "step_length_m": gait.step_length,
        "speed": gait.speed,
        "multipliers": _complex_list(gait.multipliers),
        "max_abs_multiplier": float(np.max(np.abs(gait.multipliers))),
        "stable": gait.stable,
        "time_unit": model.time_unit,
        "length_unit": model.length_unit,
        "residual": gait.residual,
    }


def _write_json(path: Path, obj: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=2, default=float))


# --- actions ----------------------------------------------------------------------------------


def _models(args) -> int:
    from bipedlab.passive import list_models

    rows = list_models()
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for r in rows:
            print(f"{r['name']:<28} {r['kind']:<9} {r['description']}")
    return 0


def _gait(args) -> int:
    from bipedlab.passive import GaitNotFound

    model = _model(args)
    guess = _guess(args.guess, model)
    _out(args)
    gait = model.find_gait(guess)
    if isinstance(gait, GaitNotFound):
        msg = {"model": model.name, "slope_rad": model.slope, "found": False, "reason": gait.reason}
        print(
            json.dumps(msg)
            if args.json
            else f"no gait found for {model.name} at slope {model.slope:g}: {gait.reason}"
        )
        return 1
    out = _gait_json(model, gait)
    if args.out:
        _gait_outputs(model, gait, args.out)
        out["out"] = str(args.out)
    if args.json:
        print(json.dumps(out))
    else:
        print(
            f"{model.name} on slope {model.slope:g} rad: {'stable' if gait.stable else 'UNSTABLE'} gait"
        )
        for n, v in zip(model.state_names, gait.state, strict=True):
            print(f"  {n:>5} = {v: .9f}")
        print(
            f"  period {gait.period:.6g} {model.time_unit}, step {gait.step_length:.6g} {model.length_unit}, "
            f"speed {gait.speed:.6g} {model.length_unit}/{model.time_unit}"
        )
        print(
            "  multipliers: " + ", ".join(f"{m.real:.5f}{m.imag:+.5f}j" for m in gait.multipliers)
        )
    return 0


def _gait_outputs(model, gait, out: Path) -> None:
    from bipedlab.passive import plots
    from bipedlab.passive.trajectory import walk

    out.mkdir(parents=True, exist_ok=True)
    tr = walk(model, gait.state, strides=6)
    tu = model.time_unit
    plots.fig_angles(tr, out / "angles.png", time_unit=tu)
    plots.fig_rates(tr, out / "rates.png", time_unit=tu)
    plots.fig_limit_cycle(tr, out / "limit_cycle.png")
    plots.fig_energy(tr, out / "energy.png", time_unit=tu)
    import pandas as pd

    df = pd.DataFrame(tr.states, columns=list(model.state_names))
    df.insert(0, "t", tr.t)
    df["stride"] = tr.stride
    df["kinetic"] = tr.kinetic
    df["potential"] = tr.potential
    df.to_csv(out / "trajectory.csv", index=False)
    _write_json(out / "gait.json", _gait_json(model, gait))


def _simulate(args) -> int:
    strides = int_in(args.strides, "--strides", 1, MAX_STRIDES)
    model = _model(args)
    state = _state(args.state, model)
    _out(args)
    with Progress("strides") as progress:
        res = model.simulate(
            state,
            strides=strides,
            record=args.out is not None,
            progress=lambda done: progress(done, strides),
        )
    out = {
        "model": model.name,
        "status": res.status.value,
        "message": res.message,
        "strides_requested": strides,
        "strides_completed": res.strides_completed,
        "final_state": {
            "names": list(model.state_names),
            "values": [float(v) for v in res.final_state],
        },
        "time_of_failure": res.time_of_failure,
        "time_unit": model.time_unit,
        "mean_period": res.mean_period,
        "mean_step_length": res.mean_step_length,
    }
    if args.out:
        import pandas as pd

        pd.DataFrame(res.states, columns=list(model.state_names)).to_csv(
            args.out / "heel_strike_states.csv", index_label="stride"
        )
        _write_json(args.out / "simulation.json", out)
    if args.json:
        print(json.dumps(out))
    else:
        print(
            f"{model.name}: {out['status']} after {out['strides_completed']}/{strides} strides "
            f"({out['message']})"
        )
        print(
            "  final state: "
            + ", ".join(
                f"{n}={v:.6g}" for n, v in zip(model.state_names, res.final_state, strict=True)
            )
        )
    return 0


def _continue(args) -> int:
    from bipedlab.passive.continuation import continue_gait

    start = finite(args.start, "--from")
    stop = finite(args.stop, "--to")
    steps = int_in(args.steps, "--steps", 1, 100_000)
    if np.any(np.diff(np.linspace(start, stop, steps + 1)) == 0.0):
        raise ParameterError(
            "--to", f"a value far enough from --from ({start!r}) for {steps} distinct steps", stop
        )
    model = _model(args)
    nonempty(args.param, "--param", "a parameter name")
    guess = _guess(args.guess, model)
    _out(args)
    with Progress("continuation") as progress:
        res = continue_gait(
            model, args.param, start, stop, steps=steps, guess=guess, progress=progress
        )
    rows = res.rows()
    summary = {
        "model": model.name,
        "param": args.param,
        "points": len(rows),
        "found": sum(r["found"] for r in rows),
        "stable": sum(bool(r.get("stable")) for r in rows),
        "bifurcations": [{"kind": b.kind, "value": b.value} for b in res.bifurcations],
    }
    if args.out:
        import pandas as pd

        from bipedlab.passive import plots

        args.out.mkdir(parents=True, exist_ok=True)
        pd.DataFrame(rows).to_csv(args.out / "continuation.csv", index=False)
        plots.fig_continuation(res, args.out / "continuation.png")
        _write_json(args.out / "continuation.json", summary)
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{model.name}: {summary['found']}/{summary['points']} gaits found, {summary['stable']} stable"
        )
        for b in res.bifurcations:
            print(f"  {b.kind} at {args.param} = {b.value:.6g}")
    return 0


def _basin(args) -> int:
    from bipedlab.passive import GaitNotFound
    from bipedlab.passive.basin import basin_slice

    model = _model(args)
    axes = tuple(a.strip() for a in args.axes.split(",")) if args.axes is not None else None
    if axes is not None and (len(axes) != 2 or not all(axes) or axes[0] == axes[1]):
        raise ParameterError(
            "--axes", f"two different names from {', '.join(model.section_names)}", args.axes
        )
    if axes is not None:
        for a in axes:
            if a not in model.section_names:
                raise ParameterError(
                    "--axes", f"names from {', '.join(model.section_names)}", args.axes
                )
    xr = floats(args.x_range, "--x-range", count=2)
    yr = floats(args.y_range, "--y-range", count=2)
    for name, r, text in (("--x-range", xr, args.x_range), ("--y-range", yr, args.y_range)):
        if r is not None and not r[0] < r[1]:
            raise ParameterError(name, "A,B with A < B", text)
    n = int_in(args.n, "--n", 2, 4000)
    strides = int_in(args.strides, "--strides", 1, 10_000)
    if args.workers is not None:
        int_in(args.workers, "--workers", 1)
    nonempty(args.scheduler, "--scheduler", "an address such as tcp://host:8786")
    _out(args)
    gait = model.find_gait()
    if isinstance(gait, GaitNotFound):
        print(f"no gait found for {model.name}: {gait.reason}")
        return 1
    with Progress("basin rows") as progress:
        b = basin_slice(
            model,
            gait,
            axes=axes,
            x_range=xr,
            y_range=yr,
            n=n,
            strides=strides,
            workers=args.workers,
            executor=args.executor,
            scheduler=args.scheduler,
            progress=progress,
        )
    summary = {
        "model": model.name,
        "axes": list(b.axes),
        "n": args.n,
        "strides": b.strides,
        "fraction_converged": b.fraction_converged,
        "counts": {
            b.legend()[int(k)]: int(c)
            for k, c in zip(*np.unique(b.codes, return_counts=True), strict=True)
        },
    }
    if args.out:
        from bipedlab.passive import plots

        args.out.mkdir(parents=True, exist_ok=True)
        import pandas as pd

        X, Y = np.meshgrid(b.x, b.y)
        legend = b.legend()
        pd.DataFrame(
            {
                b.axes[0]: X.ravel(),
                b.axes[1]: Y.ravel(),
                "code": b.codes.ravel(),
                "outcome": [legend[int(c)] for c in b.codes.ravel()],
            }
        ).to_csv(args.out / "basin.csv", index=False)
        plots.fig_basin(b, args.out / "basin.png")
        _write_json(args.out / "basin.json", summary)
    print(
        json.dumps(summary)
        if args.json
        else f"{model.name}: {100 * b.fraction_converged:.1f}% of the {args.n}x{args.n} slice converge"
    )
    return 0


def _animate(args) -> int:
    from bipedlab.passive.animate import animate
    from bipedlab.passive.trajectory import walk

    model = _model(args)
    strides = int_in(args.strides, "--strides", 1, MAX_ANIMATE_STRIDES)
    state = _state(args.state, model)
    _out(args)
    tr = walk(model, state, strides=strides)
    out = args.out or Path(".")
    path = animate(model, tr, out / f"{model.name.replace(':', '_')}.{args.format}")
    info = {
        "model": model.name,
        "file": str(path),
        "strides": len(tr.periods),
        "status": tr.status.value,
    }
    print(
        json.dumps(info)
        if args.json
        else f"wrote {path} ({len(tr.periods)} strides, {tr.status.value})"
    )
    return 0
