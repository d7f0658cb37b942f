"""Basins of attraction of a gait on a 2-D slice of initial conditions."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bipedlab._errors import BackendUnavailableError, ParameterError
from bipedlab._params import check_int, check_range
from bipedlab.passive._model import Gait, PassiveModel
from bipedlab.passive._status import CODES

#: basin cell values: >= 0 are Status codes of the failing stride; CONVERGED marks convergence
CONVERGED = -1
WALKING_NOT_CONVERGED = -2


@dataclass(frozen=True)
class Basin:
    """A basin slice.

    Attributes:
        axes: Names of the two section coordinates varied.
        x, y: Grid values of the two coordinates.
        codes: ``(len(y), len(x))`` int array: ``CONVERGED`` (-1), ``WALKING_NOT_CONVERGED``
            (-2: still walking after ``strides`` but not within ``tol``), or the code of the
            failing stride's status (``bipedlab.passive._status.CODES``).
        strides: Strides simulated per cell (at most).
        fraction_converged: Share of cells that converge.
    """

    axes: tuple[str, str]
    x: np.ndarray
    y: np.ndarray
    codes: np.ndarray
    strides: int
    gait_section: np.ndarray

    @property
    def fraction_converged(self) -> float:
        return float(np.mean(self.codes == CONVERGED))

    def legend(self) -> dict[int, str]:
        d = {CONVERGED: "converged", WALKING_NOT_CONVERGED: "walking, not converged"}
        d.update({i: s.value for i, s in enumerate(CODES) if i > 0})
        return d


def cell_outcome(
    model: PassiveModel,
    z0: np.ndarray,
    z_star: np.ndarray,
    strides: int,
    tol: float,
    rtol: float,
    atol: float,
) -> int:
    """Simulate up to ``strides`` strides from section coordinates ``z0``."""
    z = z0
    for _ in range(strides):
        st, z, _ = model.stride_map(z, rtol=rtol, atol=atol)
        if not st.ok:
            return CODES.index(st)
        if np.max(np.abs(z - z_star)) < tol:
            return CONVERGED
    return WALKING_NOT_CONVERGED


def _rows(args):
    model, ys, xs, ix, iy, z_star, strides, tol, rtol, atol = args
    ys, xs, z_star = np.asarray(ys), np.asarray(xs), np.asarray(z_star)
    out = np.empty((len(ys), len(xs)), dtype=np.int64)
    for r, yv in enumerate(ys):
        for c, xv in enumerate(xs):
            z0 = z_star.copy()
            z0[ix] = xv
            z0[iy] = yv
            out[r, c] = cell_outcome(model, z0, z_star, strides, tol, rtol, atol)
    return out


def basin_slice(
    model: PassiveModel,
    gait: Gait,
    *,
    axes: tuple[str, str] | None = None,
    x_range: tuple[float, float] | None = None,
    y_range: tuple[float, float] | None = None,
    n: int = 50,
    strides: int = 20,
    tol: float = 1e-4,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    workers: int | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Basin:
    """Which initial states on a 2-D slice through the gait converge to it.

    The two chosen section coordinates vary on an ``n x n`` grid; the others keep their gait
    values. A cell *converges* when the section state comes within ``tol`` (max norm) of the gait
    within ``strides`` strides.

    Args:
        model: The walker.
        gait: The gait whose basin is mapped.
        axes: Two names from ``model.section_names`` (default: the first two).
        x_range, y_range: Ranges of the two coordinates (default: gait value +- 50 %).
        n: Grid points per axis, >= 2.
        strides: Strides per cell, >= 1.
        tol: Convergence tolerance on the section coordinates.
        rtol, atol: Integrator tolerances (looser than for gaits: a basin is a classification).
        workers: Worker processes (default: all cores); 1 with the local executor runs inline.
        executor: ``"local"`` (process pool) or ``"dask"`` — the sweep engine's executors
            (:mod:`bipedlab.sweep`), the one engine of the project.
        scheduler: Address of an existing Dask scheduler (with ``executor="dask"``).
        progress: Called with ``(rows done, rows)``.
    """
    names = model.section_names
    if len(names) < 2:
        raise ParameterError("model", "a model with at least 2 section coordinates", model.kind)
    axes = tuple(axes) if axes else (names[0], names[1])
    if len(axes) != 2 or axes[0] == axes[1]:
        raise ParameterError("axes", f"two different names from {names}", axes)
    for a in axes:
        if a not in names:
            raise ParameterError("axes", f"names from {names}", a)
    for name, r in (("x_range", x_range), ("y_range", y_range)):
        if r is not None and not (len(r) == 2 and float(r[0]) < float(r[1])):
            raise ParameterError(name, "(A, B) with A < B", r)
    n = check_int("n", n, 2, 4000)
    strides = check_int("strides", strides, 1, 10_000)
    check_range("tol", tol, 0.0, lo_open=True)
    ix, iy = names.index(axes[0]), names.index(axes[1])
    zs = gait.section

    def rng(i, given):
        if given is not None:
            return float(given[0]), float(given[1])
        v = zs[i]
        d = max(0.5 * abs(v), 0.05)
        return v - d, v + d

    xr, yr = rng(ix, x_range), rng(iy, y_range)
    xs = np.linspace(*xr, n)
    ys = np.linspace(*yr, n)
    codes = np.empty((n, n), dtype=np.int64)
    if workers == 1 and executor == "local" and scheduler is None:
        for r in range(n):
            codes[r] = _rows((model, ys[r : r + 1], xs, ix, iy, zs, strides, tol, rtol, atol))[0]
            if progress:
                progress(r + 1, n)
        return Basin((axes[0], axes[1]), xs, ys, codes, strides, zs)
    from bipedlab.parallel import make_backend

    backend = make_backend(executor, workers=workers, scheduler=scheduler)
    try:
        n_chunks = max(1, min(n, 8 * int(getattr(backend, "workers", None) or 2)))
        chunks = [c for c in np.array_split(np.arange(n), n_chunks) if len(c)]
        handles = {}
        for k, c in enumerate(chunks):
            params = {
                "model": model,
                "ys": ys[c].tolist(),
                "xs": xs.tolist(),
                "ix": ix,
                "iy": iy,
                "z_star": zs.tolist(),
                "strides": strides,
                "tol": tol,
                "rtol": rtol,
                "atol": atol,
            }
            handles[backend.submit(basin_rows_task, [(f"rows-{k}", params, 0, 0)])] = c
        pending = list(handles)
        done_rows = 0
        while pending:
            for h in backend.wait_any(pending, timeout=1.0):
                pending.remove(h)
                (row,) = backend.result(h)
                if row["status"] != "ok":
                    raise BackendUnavailableError(
                        "basin worker",
                        row["message"],
                        "rerun with workers=1 to see the error in-process",
                    )
                c = handles[h]
                codes[c] = np.array(row["metrics"]["codes"].split(","), dtype=np.int64).reshape(
                    len(c), n
                )
                done_rows += len(c)
                if progress:
                    progress(done_rows, n)
    finally:
        backend.close()
    return Basin((axes[0], axes[1]), xs, ys, codes, strides, zs)


def basin_rows_task(params: dict, seed: int) -> dict:
    """Sweep-engine task computing rows of a basin slice (the codes as one comma-separated
    string, since task metrics are scalars)."""
    codes = _rows(
        (
            params["model"],
            params["ys"],
            params["xs"],
            params["ix"],
            params["iy"],
            params["z_star"],
            params["strides"],
            params["tol"],
            params["rtol"],
            params["atol"],
        )
    )
    return {"status": "ok", "metrics": {"codes": ",".join(str(int(c)) for c in codes.ravel())}}
