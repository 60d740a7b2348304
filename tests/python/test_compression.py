"""The compression column's constitutive checks, dry (scene compression -fluid none, docs/compression.md).

The crossings' Hertz contacts make the stack stiffen with load (strain ~ stress^m, m between 2/3
for Hertz alone and 1 for bending alone), so the modulus is a tangent about a preload: the stack
must respond linearly to load increments small against the preload, its exponent must lie in the
Hertz-bending range, and inline stacks must be stiffer than staggered ones by about the ratio the
analytical model (python/lbfe/stack_modulus.py) predicts. The saturated run's two FE integrators
(explicit central difference, the default, and implicit Newmark) must agree, and so must the
explicit and the implicit dry relaxations.
"""

from lbfe import consolidation, stack_modulus
from lbfe.summary import load_summary

# The demo's stack: staggered, n = 0.7, 4 layers, d = 8 lu; preload sigma_p/E_f = 2e-4.
PRELOAD = 2e-4
DRY = ["-scene", "compression", "-fluid", "none", "-porosity", "0.7", "-layers", "4", "-diameter_lu", "8",
       "-preload", str(PRELOAD)]
RATIO_TOLERANCE = 0.15  # inline/staggered against the analytical model
INTEGRATOR_TOLERANCE = 0.005  # explicit against implicit settlement history (measured 9.4e-4)


def dry_run(run_lbfe, tmp_path, name, *extra):
    out = tmp_path / name
    p = run_lbfe(*DRY, *extra, "-output", out, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:]
    s = load_summary(str(out))
    assert s.status == "completed", s.data.get("errors")
    return s.figures


def test_increments_on_a_preload_are_linear(run_lbfe, tmp_path):
    """E_static for increments of 0.1 and 0.2 of the preload within 3 % (the issue's linearity).

    Measured: 0.01735 and 0.01745 E_f (0.6 %); from the measured exponent m = 0.60 a power law
    predicts 1.8 % between the two secants over the increments, so 3 % fails if the stack is less
    linear than the crossings' Hertz contacts make it. Without a preload (increments from zero
    stress) the same two loads differ by 31 %: test_no_preload_is_not_linear."""
    small = dry_run(run_lbfe, tmp_path, "small", "-load", str(0.1 * PRELOAD))
    large = dry_run(run_lbfe, tmp_path, "large", "-load", str(0.2 * PRELOAD))
    e1, e2 = small["estatic_over_ef"], large["estatic_over_ef"]
    assert abs(e2 / e1 - 1) < 0.03, (e1, e2)
    # The tangent exceeds the secant by 1/m: the stack stiffens with load.
    assert e1 > 1.2 * small["esecant_over_ef"]


def test_exponent_between_hertz_and_bending(run_lbfe, tmp_path):
    """strain ~ stress^m about the preload, m = ln(eps_1/eps_p)/ln(sigma_1/sigma_p): Hertz contacts
    alone give 2/3, linear bending 1, and the model in series lies between (0.75 here); the FE
    crossings (a Hertz patch of ~0.8 lu on 2-lu facets, and the penalty's log law) come out softer
    at small loads: measured m = 0.60 staggered, 0.57 inline. Bounds 0.5 < m < 0.9: outside, the
    contact or the bending has left the physics."""
    f = dry_run(run_lbfe, tmp_path, "exp", "-load", str(0.2 * PRELOAD))
    assert 0.5 < f["static_exponent"] < 0.9, f["static_exponent"]


def test_inline_stiffer_than_staggered_by_the_model_ratio(run_lbfe, tmp_path):
    """Inline over staggered tangent moduli at n = 0.7 against the analytical model's ratio at the
    mean stress of the increment (stack_modulus.modulus(..., 'tangent')): measured 0.02046 / 0.01745 =
    1.17, model 1.33 (-12 %; the FE stacks are 40-60 % stiffer than the model in absolute terms,
    docs/compression.md). 15 % fails if the arrangements' mechanisms (bending vs stacked Hertz) are
    lost; the sign alone would not."""
    load = 0.2 * PRELOAD
    stag = dry_run(run_lbfe, tmp_path, "staggered", "-load", str(load), "-arrangement", "staggered")
    inl = dry_run(run_lbfe, tmp_path, "inline", "-load", str(load), "-arrangement", "inline")
    measured = inl["estatic_over_ef"] / stag["estatic_over_ef"]
    ds = stack_modulus.d_over_s_from_porosity(0.7)
    x = PRELOAD + 0.5 * load
    model = stack_modulus.modulus("inline", ds, 0.3, x, "tangent") / stack_modulus.modulus(
        "staggered", ds, 0.3, x, "tangent")
    assert measured > 1.0
    assert abs(measured / model - 1) < RATIO_TOLERANCE, (measured, model)


def test_one_and_two_ranks_give_the_same_history(run_lbfe, tmp_path):
    """A short saturated run (0.15 H^2/c_v, the pre-runs' values given) on 1 and 2 ranks: the top
    settlement histories agree to 1e-6 of the largest settlement (the issue's bound). Before the
    implicit contact's refresh was decided on the whole tangent, they parted at the first refresh
    the two partitions saw differently (5.7e-4 measured)."""
    args = ["-scene", "compression", "-density_ratio", "10", "-run_time", "0.15", "-static_modulus", "0.0104",
            "-permeability", "0.0532"]
    one, two = tmp_path / "np1", tmp_path / "np2"
    p = run_lbfe(*args, "-output", one, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:]
    p = run_lbfe(*args, "-output", two, np=2, timeout=900)
    assert p.returncode == 0, p.stdout[-3000:]
    a = consolidation.read_column(str(one))[consolidation.COL_TOP]
    b = consolidation.read_column(str(two))[consolidation.COL_TOP]
    assert len(a) == len(b) > 100
    worst = float(abs(a - b).max() / abs(a).max())
    print(f"1 vs 2 ranks: worst difference {worst:.3g} of the largest settlement")
    assert worst < 1e-6, worst


def test_explicit_and_implicit_integrators_agree(run_lbfe, tmp_path):
    """The saturated run's explicit central difference (lumped mass, contact at u_{n+1}, no
    damping: the default) against implicit Newmark (consistent mass, implicit contact with the
    velocity predictor, stiffness damping b = 1) over 0.3 H^2/c_v: the top settlement histories
    agree within INTEGRATOR_TOLERANCE of the largest settlement (measured 9.4e-4). On the demo: E_b/E_f
    0.01829 and 0.01830. A contact force lagged by one step, or a lost damping or mass term, moves
    the history by more."""
    args = ["-scene", "compression", "-run_time", "0.3", "-static_modulus", "0.01745", "-permeability", "0.0532"]
    hist = {}
    for kind in ("explicit", "implicit"):
        out = tmp_path / kind
        p = run_lbfe(*args, "-fe_integrator", kind, "-output", out, timeout=900)
        assert p.returncode == 0, p.stdout[-3000:]
        assert load_summary(str(out)).data["derived"]["fe_integrator"] == kind
        hist[kind] = consolidation.read_column(str(out))[consolidation.COL_TOP]
    a, b = hist["explicit"], hist["implicit"]
    assert len(a) == len(b) > 100
    worst = float(abs(a - b).max() / abs(b).max())
    print(f"explicit vs implicit: worst difference {worst:.3g} of the largest settlement")
    assert worst < INTEGRATOR_TOLERANCE, worst


def test_explicit_and_implicit_dry_relaxations_agree(run_lbfe, tmp_path):
    """The dry rest states of the explicit dynamic relaxation (-dry_relaxation explicit, the demo's:
    central difference, contact at u_{n+1}) and the implicit one (mode, the default: damped Newmark
    in pseudo-time, the contact implicit) are the same static equilibrium, so E_static and the preloaded top layer
    agree to the relaxations' stopping tolerance (-dry_rtol 1e-6 of the top displacement): measured
    8e-8 (E_static) on this stack. 1e-5 fails if either stops early or the explicit contact acts
    a step late (that shifts the equilibrium by the lag's spring force)."""
    explicit = dry_run(run_lbfe, tmp_path, "explicit", "-load", str(0.2 * PRELOAD), "-dry_relaxation", "explicit")
    mode = dry_run(run_lbfe, tmp_path, "mode", "-load", str(0.2 * PRELOAD))
    a, b = explicit["estatic_over_ef"], mode["estatic_over_ef"]
    assert abs(a / b - 1) < 1e-5, (a, b)
    assert abs(explicit["preload_strain"] / mode["preload_strain"] - 1) < 1e-5


def test_statics_dry_relaxation_and_adaptive_damping(run_lbfe, tmp_path):
    """-dry_relaxation statics (the adaptive relaxation near rest, then the static solve; the
    increment straight from the preload's rest state) against the adaptive relaxation alone (the
    static solve cut to 2 iterations, so that each try fails and the relaxation goes on): the same
    static equilibrium, E_static and the preload strain within 1e-5 (measured 1.1e-6 and 9.6e-7:
    the relaxation stops within -dry_rtol 1e-6 of rest, the static solve at a residual of 2e-8).
    The adaptive damping's frequency must be the column's lowest mode, the fixed-free
    omega_1 = (pi / 2H) sqrt(E_static / (rho_s (1 - n))) of the preloaded height H and the measured
    tangent: measured -1.2 % (the a-priori estimate it starts from is +35 %); 4 % fails if the
    Rayleigh quotient of the motion does not find the lowest mode. ~8 s on a quiet core."""
    import math
    statics, fallback = tmp_path / "statics", tmp_path / "fallback"
    p = run_lbfe(*DRY, "-dry_relaxation", "statics", "-output", statics, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:]
    assert "not converged" not in p.stdout, p.stdout[-3000:]
    p = run_lbfe(*DRY, "-dry_relaxation", "statics", "-contact_statics_max_it", "2", "-output", fallback, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:]
    assert "not converged, the relaxation goes on" in p.stdout
    a, b = load_summary(str(statics)), load_summary(str(fallback))
    assert a.status == b.status == "completed"
    for name in ("estatic_over_ef", "preload_strain"):
        assert abs(a.figures[name] / b.figures[name] - 1) < 1e-5, (name, a.figures[name], b.figures[name])
    d = b.derived
    omega_1 = math.pi / (2 * d["column_height"]) * math.sqrt(d["m_static"] / (d["rho_s"] * (1 - d["porosity"])))
    assert abs(d["dry_damping_omega"] / omega_1 - 1) < 0.04, (d["dry_damping_omega"], omega_1)
