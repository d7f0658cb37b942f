"""The committed generated code is exactly what the symbolic derivation produces."""

import math
from pathlib import Path

from bipedlab.passive import _derive


def test_generated_code_is_up_to_date():
    gen_dir = Path(_derive.__file__).parent / "_generated"
    for name, text in _derive.generated_sources().items():
        committed = (gen_dir / name).read_text()
        assert committed == text, (
            f"_generated/{name} differs from the derivation; run `python -m bipedlab.passive._derive`"
        )


def test_named_parameter_indices_match_the_parameter_vectors():
    """The index constants (generated with the code, or written beside the hand-coded models)
    pick the field they are named after from each model's parameter vector."""
    from bipedlab.passive import rimless, simplest
    from bipedlab.passive._generated import compass as gc
    from bipedlab.passive._generated import kneed as gk
    from bipedlab.passive.compass import CompassParams
    from bipedlab.passive.kneed import KneedParams

    # distinct values, so that a wrong index cannot pick an equal number by chance
    cp = CompassParams(m_h=11.0, m=3.0, a=0.4, b=0.6, slope=0.05, g=9.7, I=0.02)
    kp = KneedParams(
        m_h=4.0,
        m_t=1.1,
        m_s=0.9,
        a1=0.13,
        b1=0.12,
        a2=0.11,
        b2=0.1,
        I_t=0.01,
        I_s=0.02,
        R=0.05,
        slope=0.03,
        g=9.6,
    )
    for mod, params in ((gc, cp), (gk, kp)):
        p = params.vector()
        assert len(p) == mod.N_PARAMS == len(mod.PARAM_NAMES)
        for i, name in enumerate(mod.PARAM_NAMES):
            assert getattr(mod, _derive.param_index_name(name)) == i
            field = {"gamma": "slope"}.get(name, name)
            if hasattr(params, field):
                assert p[i] == getattr(params, field), name
    assert kp.vector()[gk.P_COS_GAMMA] == math.cos(0.03)
    rp = rimless.RimlessParams(l=0.9, n_spokes=6, slope=0.07, g=9.5, m=2.0)
    v = rp.vector()
    assert (v[rimless.P_G], v[rimless.P_GAMMA], v[rimless.P_L]) == (9.5, 0.07, 0.9)
    assert (v[rimless.P_ALPHA], v[rimless.P_M]) == (rp.alpha, 2.0)
    assert simplest.SimplestParams(slope=0.02).vector()[simplest.P_GAMMA] == 0.02
