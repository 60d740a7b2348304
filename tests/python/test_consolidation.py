"""python/lbfe/consolidation.py: de Boer's half-space, the finite column with inertia, Terzaghi, fitting.

The references are an explicit finite-difference solution of u_zz = a u_tt + b u_t written here
(leapfrog in time, central in space, damping averaged over the two time levels, a ghost node for the
loaded Neumann end), independent of the modal series and of the quadrature.
"""

import math

import numpy as np
import pytest

from lbfe import consolidation as c


def fd_telegraph(a, b, L, sigma0, M, t_out, n, t_ramp=0.0):
    """u(z, t) for u_zz = a u_tt + b u_t on [0, L]; M u_z(0, t) = -sigma(t), u(L, t) = 0, at rest at t = 0.

    sigma(t) is sigma0 (step) or the ramp sigma0 min(t/t_ramp, 1). Returns {t: u} for t in t_out.
    """
    dz = L / n
    dt = 0.5 * math.sqrt(a) * dz  # half the CFL limit
    r = (dt / dz) ** 2 / a
    d = b * dt / (2.0 * a)
    u_old = np.zeros(n + 1)
    u = np.zeros(n + 1)
    want = {int(round(to / dt)): to for to in t_out}
    out = {}
    lap = np.zeros(n + 1)
    for k in range(max(want) + 1):
        if k in want:
            out[want[k]] = u.copy()
        t = k * dt
        load = sigma0 * (min(t / t_ramp, 1.0) if t_ramp > 0 else 1.0)
        ghost = u[1] + 2.0 * dz * load / M
        lap[1:-1] = u[2:] - 2.0 * u[1:-1] + u[:-2]
        lap[0] = u[1] - 2.0 * u[0] + ghost
        new = u + 0.5 * r * lap if k == 0 else (2.0 * u - (1.0 - d) * u_old + r * lap) / (1.0 + d)
        new[-1] = 0.0
        u_old, u = u, new
    return out


# --- half-space -------------------------------------------------------------------------------------

def test_half_space_matches_finite_differences():
    # Long domain (L = 10 > front position 6/sqrt(a)): the far end is never reached. Tolerance 0.1 %
    # (measured ~1e-5 behind the front).
    a, b, L, n = 1.0, 2.0, 10.0, 4000
    fd = fd_telegraph(a, b, L, 1.0, 1.0, [1.0, 3.0, 6.0], n)
    for t, u in fd.items():
        for z in (0.0, 0.5, 2.0):
            if z > 0.8 * t / math.sqrt(a):
                continue
            exact = c.half_space_displacement(z, t, 1.0, 1.0, a, b)
            assert u[int(round(z / L * n))] == pytest.approx(exact, rel=1e-3), (t, z)


def test_half_space_surface_closed_form_agrees_with_quadrature_just_below():
    a, b = 2.0, 3.0
    surf = c.half_space_displacement(0.0, 5.0, 1.0, 1.0, a, b)
    near = c.half_space_displacement(1e-9, 5.0, 1.0, 1.0, a, b)
    assert near == pytest.approx(surf, rel=1e-6)


def test_front_travels_at_one_over_sqrt_a():
    a, b, t = 4.0, 1.0, 3.0
    front = t / math.sqrt(a)
    assert c.half_space_displacement(front * 1.001, t, 1.0, 1.0, a, b) == 0.0
    just_behind = c.half_space_displacement(front * 0.999, t, 1.0, 1.0, a, b)
    assert just_behind > 0.0
    # the displacement is continuous at the front (u rises linearly behind it)
    assert just_behind < 1e-2 * c.half_space_displacement(0.0, t, 1.0, 1.0, a, b)


def test_long_time_surface_settlement():
    a, b, M, sigma0 = 1.0, 5.0, 2.0, 0.3
    for t in (1e3, 1e5):
        u = c.half_space_displacement(0.0, t, sigma0, M, a, b)
        # the relative correction decays like a/(b t)
        assert u == pytest.approx(c.half_space_long_time(t, sigma0, M, b), rel=2 * a / (b * t))


def test_no_overflow_at_large_argument():
    u = c.half_space_displacement([0.0, 1.0, 30.0], 1e6, 1.0, 1.0, 1.0, 100.0)
    assert np.all(np.isfinite(u)) and np.all(u > 0)


# --- Terzaghi ---------------------------------------------------------------------------------------

def test_terzaghi_time_factors():
    assert c.terzaghi_time_factor(0.5) == pytest.approx(0.197, abs=1e-3)
    assert c.terzaghi_time_factor(0.9) == pytest.approx(0.848, abs=1e-3)
    T = c.terzaghi_time_factor(0.3)
    assert c.terzaghi_degree(T) == pytest.approx(0.3, abs=1e-12)


def test_terzaghi_degree_short_time_and_limits():
    assert c.terzaghi_degree(0.0) == 0.0
    for T in (1e-7, 1e-4, 0.05):
        assert c.terzaghi_degree(T) == pytest.approx(2.0 * math.sqrt(T / math.pi), rel=1e-9)
    assert c.terzaghi_degree(10.0) == pytest.approx(1.0, abs=1e-10)


def test_bottom_pressure_without_inertia():
    H, cv = 2.0, 0.5
    assert c.terzaghi_bottom_pressure([1e-6], 1.0, H, cv)[0] == pytest.approx(1.0, abs=1e-3)
    T = 1.0  # one-term limit (4/pi) exp(-pi^2 T/4) is accurate at T = 1
    p = c.terzaghi_bottom_pressure([T * H * H / cv], 1.0, H, cv)[0]
    assert p == pytest.approx(4 / math.pi * math.exp(-math.pi ** 2 * T / 4), rel=1e-4)
    ramp = c.terzaghi_bottom_pressure([3.0, 50.0], 1.0, H, cv, t_ramp=2.0)
    assert 0 < ramp[0] < 1 and ramp[1] < 1e-6


# --- finite column ----------------------------------------------------------------------------------

def test_column_without_inertia_is_terzaghi():
    H, M, b, sigma0 = 3.0, 2.0, 0.7, 0.1
    t = np.linspace(0.0, 3.0 * b * H * H, 40)
    expect = sigma0 * H / M * c.terzaghi_degree(t / (b * H * H))
    for a in (0.0, 1e-10):
        got = c.column_top_settlement(t, sigma0, H, M, a, b)
        assert np.max(np.abs(got - expect)) < 1e-6 * sigma0 * H / M


def test_column_with_inertia_matches_finite_differences():
    # a = 1, b = 10, H = 1: wave time 1, consolidation time 10, two overdamped modes. Step and ramp.
    # Tolerance 1e-4 of the static settlement (measured ~1e-6).
    a, b, H = 1.0, 10.0, 1.0
    times = [0.5, 1.5, 2.5, 5.0, 10.0, 20.0]
    for t_ramp in (0.0, 3.0):
        fd = fd_telegraph(a, b, H, 1.0, 1.0, times, 400, t_ramp=t_ramp)
        for t, u in fd.items():
            assert c.column_top_settlement(t, 1.0, H, 1.0, a, b, t_ramp=t_ramp) == pytest.approx(u[0], abs=1e-4)


def test_column_follows_half_space_before_reflection():
    a, b, H = 1.0, 4.0, 5.0
    t = np.array([1.0, 4.0, 9.0])  # < 2 sqrt(a) H, the wave's return to the top
    got = c.column_top_settlement(t, 1.0, H, 1.0, a, b)
    half = c.half_space_displacement(0.0, t, 1.0, 1.0, a, b)
    np.testing.assert_allclose(got, half, rtol=2e-4)


def test_column_underdamped_oscillates_about_static():
    a, b, H = 1.0, 0.05, 1.0
    t = np.linspace(0.0, 40.0, 2001)
    u = c.column_top_settlement(t, 1.0, H, 1.0, a, b)
    assert u.max() > 1.5  # a step on a weakly damped column overshoots
    assert c.column_top_settlement(5000.0, 1.0, H, 1.0, a, b) == pytest.approx(1.0, abs=1e-6)


def test_coefficients():
    a, b = c.coefficients(0.6, 2.0, 1.0, 0.5, 3.0, 0.2)
    rho_s, rho_f = 0.4 * 2.0, 0.6 * 1.0
    assert a == pytest.approx((0.36 * rho_s + 0.16 * rho_f) / (0.36 * 0.5))
    assert b == pytest.approx(0.2 / (3.0 * 0.5))
    assert a == pytest.approx(c.effective_density(0.6, 2.0, 1.0) / 0.5)


# --- fitting ----------------------------------------------------------------------------------------

# lattice-like numbers: H = 100, M = 0.01, K = 2, mu = 0.1: a ~ 43, b = 5, wave time ~650, b H^2 = 5e4
CASE = dict(sigma0=1e-4, H=100.0, mu=0.1, porosity=0.7, rho_s=1.0, rho_f=1.0)
M_TRUE, K_TRUE, RAMP = 0.01, 2.0, 2000.0


def _synthetic(noise=0.0, seed=1):
    t = np.linspace(0.0, 8e4, 400)
    s = c.prediction(t, CASE["sigma0"], CASE["H"], M_TRUE, K_TRUE, CASE["mu"], CASE["porosity"], CASE["rho_s"],
                     CASE["rho_f"], t_ramp=RAMP)
    if noise:
        s = s + noise * s[-1] * np.random.default_rng(seed).standard_normal(s.shape)
    return t, s


def _fit(t, s, K=None):
    return c.fit_modulus(t, s, CASE["sigma0"], CASE["H"], CASE["mu"], CASE["porosity"], CASE["rho_s"],
                         CASE["rho_f"], K=K, t_ramp=RAMP)


def test_fit_recovers_modulus_with_known_permeability():
    t, s = _synthetic()
    r = _fit(t, s, K=K_TRUE)
    assert r.M == pytest.approx(M_TRUE, rel=1e-3)
    assert r.rms_error < 1e-6 and not r.fitted_K


def test_fit_recovers_modulus_and_permeability():
    t, s = _synthetic()
    r = _fit(t, s)
    assert r.M == pytest.approx(M_TRUE, rel=1e-3)
    assert r.K == pytest.approx(K_TRUE, rel=1e-3)
    assert r.c_v == pytest.approx(K_TRUE * M_TRUE / CASE["mu"], rel=1e-3)


def test_fit_with_noise():
    t, s = _synthetic(noise=0.01)
    r = _fit(t, s)
    assert r.M == pytest.approx(M_TRUE, rel=0.02)
    assert r.K == pytest.approx(K_TRUE, rel=0.02)
    assert r.rms_error == pytest.approx(0.01, rel=0.2)  # the misfit is the noise


def test_e_avg_and_prediction_error():
    t, s = _synthetic()
    # the run ends at T = K M t/(mu H^2) = 1.6, U = 0.984: E_avg overestimates M by 1/U
    T_end = K_TRUE * M_TRUE * t[-1] / (CASE["mu"] * CASE["H"] ** 2)
    assert c.e_avg(CASE["sigma0"], CASE["H"], s) == pytest.approx(M_TRUE / c.terzaghi_degree(T_end), rel=1e-3)
    assert c.prediction_rms_error(s, s) == 0.0
    assert c.prediction_rms_error(s, 1.01 * s) == pytest.approx(0.01 * np.sqrt(np.mean(s ** 2)) / s[-1])
