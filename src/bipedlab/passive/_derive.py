"""Symbolic derivation of the passive walkers' equations of motion and impact maps (sympy).

Every model is a planar chain of rigid bodies (mass, centroidal inertia, CoM position and body
angle as functions of the generalised coordinates). From that description this module derives,
without simplification shortcuts that could hide errors:

* the mass matrix ``M(q) = sum_b m_b Jv_b^T Jv_b + I_b Jw_b^T Jw_b``,
* the Coriolis/centrifugal and gravity vector ``h(q, qd) = C(q, qd) qd + G(q)`` from the
  Christoffel symbols of ``M`` and ``G = dV/dq``,
* the kinetic and potential energies,
* the matrices of the impulsive impact equations in *extended* (floating-hip) coordinates,
  ``[D_e  -E^T; E  0] [qd_e+; F] = [D_e qd_e-; 0]``, which is conservation of angular momentum
  about the impact point and of each non-impacting sub-chain about its joint (see
  ``docs/passive_derivation.md``).

Conventions (world frame): ``x`` horizontal in the walking direction, ``y`` up, gravity ``-g y``.
Every link angle is measured from the upward vertical, counter-clockwise positive, and the unit
vector ``u(theta) = (-sin theta, cos theta)`` points *up* the link. The ground is the line through
the origin of slope ``gamma`` going down in ``+x``: tangent ``t = (cos g, -sin g)``, normal
``n = (sin g, cos g)``. Feet are arcs of radius ``R`` (``R = 0``: point feet) centred on the leg
axis at distance ``R`` above the leg's end; a stance foot rolls without slipping.

:func:`generate` writes the numeric modules in ``_generated/``; the test suite re-runs it and fails
if the committed files differ.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import sympy as sp

g, gamma = sp.symbols("g gamma", positive=True)


def u(th: sp.Expr) -> sp.Matrix:
    """Unit vector pointing up a link at angle ``th`` from the vertical."""
    return sp.Matrix([-sp.sin(th), sp.cos(th)])


T_HAT = sp.Matrix([sp.cos(gamma), -sp.sin(gamma)])
N_HAT = sp.Matrix([sp.sin(gamma), sp.cos(gamma)])


@dataclass
class Body:
    """A rigid body of the chain: mass, centroidal inertia, CoM position and angle."""

    name: str
    m: sp.Expr
    inertia: sp.Expr
    pos: sp.Matrix
    angle: sp.Expr


@dataclass
class Phase:
    """Equations of motion of one continuous phase, as sympy expressions."""

    name: str
    q: list[sp.Symbol]
    qd: list[sp.Symbol]
    M: sp.Matrix
    h: sp.Matrix
    T: sp.Expr
    V: sp.Expr


def _jac(vec: sp.Matrix, q: list[sp.Symbol]) -> sp.Matrix:
    return vec.jacobian(sp.Matrix(q))


def mass_matrix(bodies: list[Body], q: list[sp.Symbol]) -> sp.Matrix:
    n = len(q)
    M = sp.zeros(n, n)
    for b in bodies:
        Jv = _jac(b.pos, q)
        Jw = _jac(sp.Matrix([b.angle]), q)
        M += b.m * (Jv.T * Jv) + b.inertia * (Jw.T * Jw)
    return M.applyfunc(lambda e: sp.trigsimp(sp.expand_trig(sp.expand(e))))


def potential(bodies: list[Body]) -> sp.Expr:
    return sum((b.m * g * b.pos[1] for b in bodies), sp.Integer(0))


def coriolis_gravity(M: sp.Matrix, V: sp.Expr, q: list, qd: list) -> sp.Matrix:
    """``h = C qd + G`` with ``C`` from the Christoffel symbols of ``M``."""
    n = len(q)
    h = sp.zeros(n, 1)
    for i in range(n):
        acc = sp.Integer(0)
        for j in range(n):
            for k in range(n):
                c = (sp.diff(M[i, j], q[k]) + sp.diff(M[i, k], q[j]) - sp.diff(M[j, k], q[i])) / 2
                acc += c * qd[j] * qd[k]
        h[i] = sp.trigsimp(sp.expand(acc)) + sp.diff(V, q[i])
    return h


def make_phase(name: str, bodies: list[Body], q: list, qd: list) -> Phase:
    M = mass_matrix(bodies, q)
    V = potential(bodies)
    qdv = sp.Matrix(qd)
    T = (qdv.T * M * qdv)[0] / 2
    return Phase(name, q, qd, M, coriolis_gravity(M, V, q, qd), T, V)


# --------------------------------------------------------------------------------------------
# Models
# --------------------------------------------------------------------------------------------

# kneed walker parameters (names are the numeric parameter vector's order)
KNEED_PARAMS = (
    "g",
    "gamma",
    "m_h",
    "m_t",
    "m_s",
    "a1",
    "b1",
    "a2",
    "b2",
    "I_t",
    "I_s",
    "R",
    "cos_gamma",
    "sin_gamma",
)
m_h, m_t, m_s, a1, b1, a2, b2, I_t, I_s, R = sp.symbols(
    "m_h m_t m_s a1 b1 a2 b2 I_t I_s R", nonnegative=True
)
l_s = a1 + b1  # shank length
l_t = a2 + b2  # thigh length
L_leg = l_s + l_t

th1, th2, th3 = sp.symbols("th1 th2 th3")
w1, w2, w3 = sp.symbols("w1 w2 w3")


def kneed_bodies(stance_hip: sp.Matrix, locked: bool, swing_shank_angle: sp.Expr) -> list[Body]:
    """Bodies of the kneed walker given the hip position (stance leg rigid, knee locked)."""
    H = stance_hip
    st_shank = H - (L_leg - a1) * u(th1)
    st_thigh = H - b2 * u(th1)
    sw_thigh = H - b2 * u(th2)
    knee = H - l_t * u(th2)
    sw_shank = knee - b1 * u(swing_shank_angle)
    return [
        Body("hip", m_h, sp.Integer(0), H, sp.Integer(0)),
        Body("stance_thigh", m_t, I_t, st_thigh, th1),
        Body("stance_shank", m_s, I_s, st_shank, th1),
        Body("swing_thigh", m_t, I_t, sw_thigh, th2),
        Body("swing_shank", m_s, I_s, sw_shank, swing_shank_angle),
    ]


def rolling_hip(theta: sp.Expr, leg_length: sp.Expr) -> sp.Matrix:
    """Hip position of a stance leg whose arc foot (radius R) rolls on the slope."""
    centre = -R * theta * T_HAT + R * N_HAT
    return centre + (leg_length - R) * u(theta)


def kneed_phases() -> dict[str, Phase]:
    hip = rolling_hip(th1, L_leg)
    unlocked = make_phase("unlocked", kneed_bodies(hip, False, th3), [th1, th2, th3], [w1, w2, w3])
    locked = make_phase("locked", kneed_bodies(hip, True, th2), [th1, th2], [w1, w2])
    return {"unlocked": unlocked, "locked": locked}


COMPASS_PARAMS = ("g", "gamma", "m_h", "m", "a", "b", "I")
m_leg, a_c, b_c, I_c = sp.symbols("m a b I", nonnegative=True)


def compass_bodies(H: sp.Matrix) -> list[Body]:
    return [
        Body("hip", m_h, sp.Integer(0), H, sp.Integer(0)),
        Body("stance_leg", m_leg, I_c, H - b_c * u(th1), th1),
        Body("swing_leg", m_leg, I_c, H - b_c * u(th2), th2),
    ]


def compass_phases() -> dict[str, Phase]:
    H = (a_c + b_c) * u(th1)  # point feet
    return {"swing": make_phase("swing", compass_bodies(H), [th1, th2], [w1, w2])}


# --------------------------------------------------------------------------------------------
# Impacts in extended coordinates
# --------------------------------------------------------------------------------------------

xh, yh, vxh, vyh = sp.symbols("xh yh vxh vyh")


@dataclass
class ImpactSystem:
    """Matrices of an impact in extended coordinates ``qe = (x_hip, y_hip, angles...)``.

    ``De``: extended mass matrix; ``E``: Jacobian of the new contact point's velocity (2 x ne);
    ``Jh``: hip velocity Jacobian of the constrained (pre-impact) coordinates (2 x n).
    """

    De: sp.Matrix
    E: sp.Matrix
    Jh: sp.Matrix


def _impact(bodies_free: list[Body], qe: list, contact_vel: sp.Matrix, hip: sp.Matrix, q: list):
    De = mass_matrix(bodies_free, qe)
    E = contact_vel.jacobian(sp.Matrix([vxh, vyh] + [sp.Symbol("w" + s.name[2:]) for s in qe[2:]]))
    Jh = _jac(hip, q)
    return ImpactSystem(De, E.applyfunc(sp.simplify), Jh)


def kneed_heel_impact() -> ImpactSystem:
    """Heel strike of the kneed walker (swing knee locked: swing leg angle th2)."""
    H = sp.Matrix([xh, yh])
    bodies = kneed_bodies(H, True, th2)
    qe = [xh, yh, th1, th2]
    # new contact: material point of the swing leg at the arc's lowest point
    centre_sw = H - (L_leg - R) * u(th2)
    v_centre = centre_sw.jacobian(sp.Matrix(qe)) * sp.Matrix([vxh, vyh, w1, w2])
    v_contact = v_centre + w2 * R * T_HAT
    return _impact(bodies, qe, v_contact, rolling_hip(th1, L_leg), [th1, th2])


def compass_heel_impact() -> ImpactSystem:
    H = sp.Matrix([xh, yh])
    bodies = compass_bodies(H)
    qe = [xh, yh, th1, th2]
    foot_sw = H - (a_c + b_c) * u(th2)
    v_contact = foot_sw.jacobian(sp.Matrix(qe)) * sp.Matrix([vxh, vyh, w1, w2])
    return _impact(bodies, qe, v_contact, (a_c + b_c) * u(th1), [th1, th2])


# --------------------------------------------------------------------------------------------
# Code generation
# --------------------------------------------------------------------------------------------

_HEADER = '''"""GENERATED by bipedlab.passive._derive.generate() -- do not edit by hand.

Model: {model}. Parameter vector p = {params}.
State: angles q = {q}, rates qd = {qd} (rad, rad/s; angles from the upward vertical, CCW positive).
"""

from math import cos, sin

import numba as nb

_jit = nb.njit(cache=True, fastmath=False)

#: names of the parameter vector's entries, in order
PARAM_NAMES = {params}
#: index of each parameter in the parameter vector ``p``
{constants}
N_PARAMS = {n_params}
'''


def param_index_name(name: str) -> str:
    """The generated index constant of a parameter (``"m_h"`` -> ``"P_M_H"``)."""
    return "P_" + name.upper()


def _header(model: str, params: tuple[str, ...], q: str, qd: str) -> str:
    constants = "\n".join(f"{param_index_name(n)} = {i}" for i, n in enumerate(params))
    return _HEADER.format(
        model=model, params=params, q=q, qd=qd, constants=constants, n_params=len(params)
    )


def _named_params(src: str, params: tuple[str, ...]) -> str:
    """Replace positional parameter reads ``p[5]`` by named ones ``p[P_A1]``.

    The derivation and CSE run on the positional symbols (so the generated arithmetic, and
    therefore every number, is the same as with positional reads); only the text changes.
    """
    import re

    return re.sub(r"\bp\[(\d+)\]", lambda m: f"p[{param_index_name(params[int(m[1])])}]", src)


def _printer():
    from sympy.printing.pycode import PythonCodePrinter

    class P(PythonCodePrinter):
        def _print_Pow(self, expr, rational=False):
            b, e = expr.as_base_exp()
            if e == 2:
                return f"({self._print(b)})*({self._print(b)})"
            if e == -1:
                return f"1.0/({self._print(b)})"
            return super()._print_Pow(expr, rational)

    return P({"fully_qualified_modules": False, "standard": "python3"})


_ALL_PARAM_SYMBOLS = (g, gamma, m_h, m_t, m_s, a1, b1, a2, b2, I_t, I_s, R, m_leg, a_c, b_c, I_c)


def _subs_map(params: tuple[str, ...], qs: list, qds: list) -> dict:
    m: dict = {}
    index = {name: i for i, name in enumerate(params)}
    for sym in _ALL_PARAM_SYMBOLS:
        if sym.name in index:
            m[sym] = sp.Symbol(f"p[{index[sym.name]}]")
    if "cos_gamma" in index:  # precomputed in the parameter vector
        m[sp.cos(gamma)] = sp.Symbol(f"p[{index['cos_gamma']}]")
        m[sp.sin(gamma)] = sp.Symbol(f"p[{index['sin_gamma']}]")
    for i, s in enumerate(qs):
        m[s] = sp.Symbol(f"q[{i}]")
    for i, s in enumerate(qds):
        m[s] = sp.Symbol(f"qd[{i}]")
    return m


def _fill_function(fname: str, args: str, outs: list[tuple[str, sp.Expr]], smap: dict) -> str:
    """A numba function computing the expressions ``outs`` (target, expr) with CSE."""
    pr = _printer()
    exprs = [sp.sympify(e).xreplace(smap) for _, e in outs]
    repl, red = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    lines = [f"@_jit\ndef {fname}({args}):"]
    for sym, e in repl:
        lines.append(f"    {sym} = {pr.doprint(e)}")
    for (target, _), e in zip(outs, red, strict=True):
        lines.append(f"    {target} = {pr.doprint(e)}")
    if len(lines) == 1:
        lines.append("    pass")
    return "\n".join(lines) + "\n"


def _scalar_function(fname: str, args: str, expr: sp.Expr, smap: dict) -> str:
    src = _fill_function(fname, args, [("_r", expr)], smap)
    return src + "    return _r\n"


def _mh_code(name: str, ph: Phase, smap: dict, extra: dict | None = None) -> str:
    n = len(ph.q)
    sub = extra or {}
    sym = [(f"_M{i}{j}", ph.M[i, j].subs(sub)) for i in range(n) for j in range(i, n)]
    sym += [(f"_h{i}", ph.h[i].subs(sub)) for i in range(n)]
    src = _fill_function(name, "q, qd, p", sym, smap)
    return src + "    return " + ", ".join(t for t, _ in sym) + "\n"


def _phase_code(
    prefix: str, ph: Phase, params: tuple[str, ...], *, point_foot_variant: bool = False
) -> str:
    smap = _subs_map(params, ph.q, ph.qd)
    n = len(ph.q)
    parts = []
    parts.append(
        _fill_function(
            f"{prefix}_mass",
            "q, p, M",
            [(f"M[{i}, {j}]", ph.M[i, j]) for i in range(n) for j in range(n)],
            smap,
        )
    )
    parts.append(
        _fill_function(
            f"{prefix}_bias", "q, qd, p, h", [(f"h[{i}]", ph.h[i]) for i in range(n)], smap
        )
    )
    parts.append(_mh_code(f"{prefix}_mh", ph, smap))
    if point_foot_variant:  # R = 0: half the trigonometric terms vanish (the hot path)
        parts.append(_mh_code(f"{prefix}_mh_point", ph, smap, {R: 0}))
    parts.append(_scalar_function(f"{prefix}_kinetic", "q, qd, p", ph.T, smap))
    parts.append(_scalar_function(f"{prefix}_potential", "q, p", ph.V, smap))
    return "\n\n".join(parts)


def _impact_code(prefix: str, imp: ImpactSystem, params: tuple[str, ...], q: list) -> str:
    smap = _subs_map(params, q, [])
    ne = imp.De.shape[0]
    n = imp.Jh.shape[1]
    outs = [(f"De[{i}, {j}]", imp.De[i, j]) for i in range(ne) for j in range(ne)]
    outs += [(f"E[{i}, {j}]", imp.E[i, j]) for i in range(2) for j in range(ne)]
    outs += [(f"Jh[{i}, {j}]", imp.Jh[i, j]) for i in range(2) for j in range(n)]
    return _fill_function(f"{prefix}_matrices", "q, p, De, E, Jh", outs, smap)


def generated_sources() -> dict[str, str]:
    """Source text of each generated module, keyed by file name."""
    out = {}
    kp = kneed_phases()
    src = _header(
        "kneed walker",
        KNEED_PARAMS,
        "(th1 stance, th2 swing thigh, th3 swing shank)",
        "(w1, w2, w3)",
    )
    body = _phase_code("unlocked", kp["unlocked"], KNEED_PARAMS, point_foot_variant=True)
    body += "\n\n" + _phase_code("locked", kp["locked"], KNEED_PARAMS, point_foot_variant=True)
    body += "\n\n" + _impact_code("heel", kneed_heel_impact(), KNEED_PARAMS, [th1, th2])
    out["kneed.py"] = src + "\n\n" + _named_params(body, KNEED_PARAMS)
    cp = compass_phases()
    src = _header("compass gait", COMPASS_PARAMS, "(th1 stance, th2 swing)", "(w1, w2)")
    body = _phase_code("swing", cp["swing"], COMPASS_PARAMS)
    body += "\n\n" + _impact_code("heel", compass_heel_impact(), COMPASS_PARAMS, [th1, th2])
    out["compass.py"] = src + "\n\n" + _named_params(body, COMPASS_PARAMS)
    return out


def generate(directory: Path | None = None) -> list[Path]:
    """Write the generated modules (default: this package's ``_generated/``)."""
    directory = Path(directory) if directory else Path(__file__).parent / "_generated"
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in generated_sources().items():
        path = directory / name
        path.write_text(text)
        written.append(path)
    init = directory / "__init__.py"
    if not init.exists():
        init.write_text('"""Generated numeric code (see bipedlab.passive._derive)."""\n')
    return written


if __name__ == "__main__":  # pragma: no cover
    for p in generate():
        print("wrote", p)
