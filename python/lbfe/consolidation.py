"""One-dimensional consolidation of a saturated column with inertia, and fitting E_b to a run.

The solid displacement u(z, t) of a column of incompressible solid and fluid obeys

    u_zz = a u_tt + b u_t,
    a = [(n_F)^2 rho_S + (n_S)^2 rho_F] / [(n_F)^2 M],   b = mu / (K M)

(de Boer, Ehlers & Liu, Arch. Appl. Mech. 63 (1993) 59), with partial densities rho_S = n_S rho_SR,
rho_F = n_F rho_FR, constrained modulus M (the tangent bulk modulus E_b), intrinsic permeability K
and dynamic viscosity mu; 1/b = K M / mu is Terzaghi's consolidation coefficient c_v.

z points down from the loaded, drained surface; u is positive downwards, so a compressive load gives
a positive settlement. Everything here returns settlement as a positive number.

Contents:
  coefficients                    a and b from the material data
  half_space_displacement         de Boer's step-load solution for the half-space
  column_top_settlement           finite column (drained top, impermeable fixed bottom), modal series
                                  with each mode an exactly integrated damped oscillator; step or ramp
  terzaghi_degree, terzaghi_time_factor, terzaghi_bottom_pressure   the inertia-free limit
  fit_modulus, prediction, prediction_rms_error, e_avg              fitting a simulated history
  analyse_run                     figures of a `compression` run directory

    /usr/bin/python3 -m lbfe.consolidation RUN_DIRECTORY [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import sys
from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np
from scipy import integrate, optimize, special

from .summary import load_summary

# --- names in a `compression` run directory (align with the C++ scene here) ----------------------
CSV_FILE = "column.csv"
RESULT_FILE = "consolidation.json"
COL_STEP = "step"
COL_TIME = "time"
COL_TOP = "top_displacement"  # displacement of the loaded surface; either sign (see read_column)
COL_PRESSURE = "bottom_pressure"  # pore pressure at the impermeable bottom
COL_FLUX = "top_flux"  # fluid flux through the drained top
LAYER_PATTERN = re.compile(r"^layer_(\d+)$")  # mean displacement of fibre layer K
REQUIRED_COLUMNS = (COL_TIME, COL_TOP)

# summary["derived"] keys, lattice units
KEY_HEIGHT = "column_height"  # H, drainage length = column height
KEY_SIGMA0 = "sigma0"  # applied compressive stress (magnitude)
KEY_VISCOSITY = "viscosity"  # dynamic viscosity mu (= rho_f nu)
KEY_POROSITY = "porosity"  # n_F
KEY_RHO_S = "rho_s"  # intrinsic solid density rho_SR
KEY_RHO_F = "rho_f"  # intrinsic fluid density rho_FR
KEY_PERMEABILITY = "k_permeability"  # intrinsic permeability K from a permeability run (optional)
KEY_M_STATIC = "m_static"  # modulus from a static compression run, for the prediction (optional)
KEY_RAMP = "ramp_time"  # load ramped linearly to sigma0 over this time (optional, 0 = step)
KEY_LOAD_START = "load_start_time"  # time at which the load starts (optional, default 0)
REQUIRED_KEYS = (KEY_HEIGHT, KEY_SIGMA0)

T50 = 0.197  # Terzaghi time factors, for reference (U = 50 %, 90 %)
T90 = 0.848


# --- coefficients --------------------------------------------------------------------------------

def coefficients(porosity, rho_s_intrinsic, rho_f_intrinsic, M, K, mu):
    """(a, b) of u_zz = a u_tt + b u_t (de Boer et al. 1993); b = mu/(K M) = 1/c_v."""
    nf = float(porosity)
    ns = 1.0 - nf
    if not 0.0 < nf < 1.0:
        raise ValueError(f"porosity must lie in (0, 1), got {porosity}")
    rho_s = ns * rho_s_intrinsic
    rho_f = nf * rho_f_intrinsic
    a = (nf * nf * rho_s + ns * ns * rho_f) / (nf * nf * M)
    b = mu / (K * M)
    return a, b


def effective_density(porosity, rho_s_intrinsic, rho_f_intrinsic):
    """rho_eff with a = rho_eff / M: rho_S + (n_S/n_F)^2 rho_F (partial densities)."""
    nf = float(porosity)
    ns = 1.0 - nf
    return ns * rho_s_intrinsic + (ns / nf) ** 2 * nf * rho_f_intrinsic


# --- half-space -----------------------------------------------------------------------------------

def _half_space_point(z, t, a, b):
    """int_{sqrt(a) z}^t exp(-b tau/2a) I0(b sqrt(tau^2 - a z^2)/2a) dtau, z >= 0, t >= 0."""
    c = b / (2.0 * a)
    tau0 = math.sqrt(a) * z
    if t <= tau0:
        return 0.0
    if tau0 == 0.0:
        # d/dx [x e^-x (I0 + I1)] = e^-x I0, so the surface integral is closed-form.
        x = c * t
        return t * (special.i0e(x) + special.i1e(x))
    # tau = tau0 cosh(s) removes the square-root behaviour at the front; the exponent
    # -c tau + c sqrt(tau^2 - tau0^2) = -c tau0 e^-s is combined with I0 through i0e.
    ct0 = c * tau0
    s_end = math.acosh(t / tau0)

    def f(s):
        sh = math.sinh(s)
        return tau0 * sh * math.exp(-ct0 * math.exp(-s)) * special.i0e(ct0 * sh)

    val, _ = integrate.quad(f, 0.0, s_end, epsabs=0.0, epsrel=1e-11, limit=400)
    return val


def half_space_displacement(z, t, sigma0, M, a, b):
    """Settlement u(z, t) of a half-space under a compressive step load sigma0 at t = 0 (de Boer 1993).

    u = sigma0/(sqrt(a) M) int_0^t e^{-b tau/2a} I0(b sqrt(tau^2 - a z^2)/2a) H(tau - sqrt(a) z) dtau.
    z, t broadcast; u = 0 ahead of the front z = t/sqrt(a).
    """
    if a <= 0:
        raise ValueError("the half-space solution needs a > 0 (inertia)")
    z, t = np.broadcast_arrays(np.asarray(z, float), np.asarray(t, float))
    out = np.empty(z.shape)
    for idx in np.ndindex(z.shape):
        out[idx] = _half_space_point(float(z[idx]), float(t[idx]), a, b)
    out *= sigma0 / (math.sqrt(a) * M)
    return out if out.ndim else float(out)


def half_space_long_time(t, sigma0, M, b):
    """Long-time surface settlement of the half-space, (2 sigma0/M) sqrt(t/(pi b))."""
    return 2.0 * sigma0 / M * np.sqrt(np.asarray(t, float) / (math.pi * b))


# --- finite column, modal series ------------------------------------------------------------------
# Column 0 <= z <= H, load at z = 0 (drained, M u_z = -sigma0), u = 0 at z = H (impermeable, fixed).
# u = sigma0 (H - z)/M + sum_m c_m cos(k_m z) q_m(t), k_m = (2m+1) pi/(2H),
# c_m = -8 sigma0 H/(M (2m+1)^2 pi^2), and a q'' + b q' + k^2 q = 0, q(0) = 1, q'(0) = 0.
# Writing gamma = b/2a and beta = sqrt(b^2 - 4 a k^2)/2a (real or imaginary):
#   q = e^{-gamma t} [cosh(beta t) + gamma sinh(beta t)/beta],
#   Q = int_0^t q = b (1 - q)/k^2 + e^{-gamma t} sinh(beta t)/beta   (from integrating the ODE once).

def _modes(k2, a, b, t):
    """q and Sc = e^{-gamma t} sinh(beta t)/beta for wavenumbers^2 k2 (row) at times t >= 0 (column)."""
    t = t[:, None]
    k2 = k2[None, :]
    if a == 0.0:
        return np.exp(-k2 * t / b), np.zeros(np.broadcast(t, k2).shape)
    gamma = b / (2.0 * a)
    disc = b * b - 4.0 * a * k2
    over = disc > 0.0
    q = np.empty(np.broadcast(t, k2).shape)
    sc = np.empty_like(q)
    if np.any(over):
        s = np.sqrt(np.where(over, disc, 1.0))
        beta = s / (2.0 * a)
        x = beta * t
        r_slow = -2.0 * k2 / (b + s)  # beta - gamma, without cancellation
        r_fast = -(b + s) / (2.0 * a)  # -(beta + gamma)
        e1 = np.exp(r_slow * t)
        e2 = np.exp(r_fast * t)
        sh = 0.5 * (e1 - e2)  # e^{-gamma t} sinh(beta t)
        q_big = 0.5 * (e1 + e2) + (b / s) * sh
        sc_big = sh / beta
        e = np.exp(-gamma * t)
        x2 = x * x
        sc_small = e * t * (1.0 + x2 / 6.0 + x2 * x2 / 120.0)
        q_small = e * (1.0 + x2 / 2.0 + x2 * x2 / 24.0) + gamma * sc_small
        small = x < 1e-3
        sel = np.broadcast_to(over, q.shape)
        q = np.where(sel, np.where(small, q_small, q_big), q)
        sc = np.where(sel, np.where(small, sc_small, sc_big), sc)
    if not np.all(over):
        under = ~over
        omega = np.sqrt(np.where(under, -disc, 0.0)) / (2.0 * a)
        e = np.exp(-gamma * t)
        sc_u = e * t * np.sinc(omega * t / math.pi)
        q_u = e * np.cos(omega * t) + gamma * sc_u
        sel = np.broadcast_to(under, q.shape)
        q = np.where(sel, q_u, q)
        sc = np.where(sel, sc_u, sc)
    return q, sc


def _overdamped_count(H, a, b):
    """Number of overdamped modes (b^2 > 4 a k_m^2); inf without inertia."""
    if a == 0.0:
        return math.inf
    k_c = b / (2.0 * math.sqrt(a))
    return max(0.0, (2.0 * H * k_c / math.pi - 1.0) / 2.0 + 1.0)


def default_modes(H, a, b):
    """Modes used by column_top_settlement: all overdamped ones and a few hundred more, at most 4000."""
    m_c = _overdamped_count(H, a, b)
    return int(min(400 + 4 * m_c, 4000))


def _triangle(theta):
    """sum_m 8/((2m+1)^2 pi^2) cos((2m+1) theta) = 1 - 2|theta|/pi on [-pi, pi], 2 pi-periodic."""
    th = np.mod(theta, 2.0 * math.pi)
    return 1.0 - 2.0 * np.minimum(th, 2.0 * math.pi - th) / math.pi


def _column_sum(t, H, a, b, n_modes, integrated):
    """sum_m w_m q_m(t) (or sum w_m Q_m(t) when integrated), w_m = 8/((2m+1)^2 pi^2), t >= 0.

    The step sum converges like 1/m at the wave fronts; when every mode past the truncation is
    underdamped their sum is replaced by e^{-gamma t} x (triangle wave - its first n_modes terms), the
    undamped-frequency limit of those modes (error ~ m_c/n_modes^2).
    """
    total = np.zeros(t.shape)
    tail_ok = (not integrated) and a > 0.0 and n_modes >= 2 * _overdamped_count(H, a, b) + 1
    theta = math.pi * t / (2.0 * H * math.sqrt(a)) if a > 0.0 else None
    cos_part = np.zeros(t.shape)
    for m0 in range(0, n_modes, 512):
        m = np.arange(m0, min(n_modes, m0 + 512), dtype=float)
        odd = 2.0 * m + 1.0
        w = 8.0 / (odd * odd * math.pi ** 2)
        k2 = (odd * math.pi / (2.0 * H)) ** 2
        q, sc = _modes(k2, a, b, t)
        if integrated:
            total += (b * (1.0 - q) / k2 + sc) @ w
        else:
            total += q @ w
            if tail_ok:
                cos_part += np.cos(theta[:, None] * odd[None, :]) @ w
    if tail_ok:
        total += np.exp(-b / (2.0 * a) * t) * (_triangle(theta) - cos_part)
    return total


def column_top_settlement(t, sigma0, H, M, a, b, t_ramp=0.0, n_modes=None):
    """Top settlement of a column of height H (drained loaded top, impermeable fixed bottom).

    Load: step sigma0 at t = 0 (t_ramp <= 0) or linear ramp to sigma0 over t_ramp, then constant.
    a = 0 gives Terzaghi's series (sigma0 H/M)[1 - sum 8/((2m+1)^2 pi^2) exp(-(2m+1)^2 pi^2 t/(4 b H^2))].
    The ramp is the step response superposed (Duhamel): u = (F(t) - F(t - t_ramp))/t_ramp, F = int u_step.
    """
    t = np.asarray(t, float)
    scalar = t.ndim == 0
    t = np.atleast_1d(t)
    if n_modes is None:
        n_modes = default_modes(H, a, b)
    scale = sigma0 * H / M
    if t_ramp is None or t_ramp <= 0.0:
        tp = np.maximum(t, 0.0)
        u = scale * (1.0 - _column_sum(tp, H, a, b, n_modes, integrated=False))
        u = np.where(t > 0.0, u, 0.0)
    else:
        def F(tt):
            tp = np.maximum(tt, 0.0)
            return np.where(tt > 0.0, tp - _column_sum(tp, H, a, b, n_modes, integrated=True), 0.0)

        u = scale * (F(t) - F(t - t_ramp)) / t_ramp
    return float(u[0]) if scalar else u


# --- Terzaghi (no inertia) ------------------------------------------------------------------------

def terzaghi_degree(T):
    """Degree of consolidation U(T) = 1 - sum_m 8/((2m+1)^2 pi^2) exp(-(2m+1)^2 pi^2 T/4), T = c_v t/H^2."""
    T = np.asarray(T, float)
    scalar = T.ndim == 0
    T = np.atleast_1d(T)
    U = np.zeros(T.shape)
    tiny = (T > 0) & (T < 1e-6)
    U[tiny] = 2.0 * np.sqrt(T[tiny] / math.pi)  # short-time limit; the images add ~exp(-1/T)
    big = T >= 1e-6
    if np.any(big):
        n = int(math.ceil(math.sqrt(160.0 / (math.pi ** 2 * T[big].min())) / 2.0)) + 2
        odd = 2.0 * np.arange(n) + 1.0
        w = 8.0 / (odd * odd * math.pi ** 2)
        U[big] = 1.0 - np.exp(-np.outer(T[big], odd * odd) * math.pi ** 2 / 4.0) @ w
    return float(U[0]) if scalar else U


def terzaghi_time_factor(U):
    """Inverse of terzaghi_degree: T with U(T) = U, 0 < U < 1."""
    if not 0.0 < U < 1.0:
        raise ValueError(f"degree of consolidation must lie in (0, 1), got {U}")
    return optimize.brentq(lambda T: terzaghi_degree(T) - U, 0.0, 50.0, xtol=1e-14, rtol=1e-14)


def terzaghi_bottom_pressure(t, sigma0, H, c_v, t_ramp=0.0):
    """Pore pressure at the impermeable bottom, without inertia (Terzaghi):
    p = sigma0 sum_m 4 (-1)^m/((2m+1) pi) exp(-lambda_m t), lambda_m = (2m+1)^2 pi^2 c_v/(4 H^2);
    a ramp load superposes the step response."""
    t = np.atleast_1d(np.asarray(t, float))
    n = 4000
    odd = 2.0 * np.arange(n) + 1.0
    w = 4.0 * (-1.0) ** np.arange(n) / (odd * math.pi)
    lam = odd * odd * math.pi ** 2 * c_v / (4.0 * H * H)
    if t_ramp is None or t_ramp <= 0.0:
        tp = np.maximum(t, 0.0)
        return np.where(t > 0.0, sigma0 * (np.exp(-np.outer(tp, lam)) @ w), 0.0)

    def P(tt):
        tp = np.maximum(tt, 0.0)[:, None]
        return (-np.expm1(-tp * lam[None, :]) / lam[None, :]) @ w

    return sigma0 * (P(t) - P(t - t_ramp)) / t_ramp


# --- fitting ---------------------------------------------------------------------------------------

def _a_coefficient(M, porosity, rho_s, rho_f):
    if porosity is None or rho_s is None or rho_f is None:
        return 0.0
    return effective_density(porosity, rho_s, rho_f) / M


def prediction(t, sigma0, H, M, K, mu, porosity=None, rho_s=None, rho_f=None, t_ramp=0.0, n_modes=None):
    """Predicted top settlement for modulus M and permeability K (inertia included when porosity and
    both densities are given)."""
    a = _a_coefficient(M, porosity, rho_s, rho_f)
    b = mu / (K * M)
    return column_top_settlement(t, sigma0, H, M, a, b, t_ramp=t_ramp, n_modes=n_modes)


def prediction_rms_error(sim, pred):
    """rms(sim - pred) relative to the final simulated settlement."""
    sim = np.asarray(sim, float)
    pred = np.asarray(pred, float)
    return float(np.sqrt(np.mean((sim - pred) ** 2)) / abs(sim[-1]))


def e_avg(sigma0, H, settlement):
    """Secant modulus sigma0 / final strain (final = last value of the settlement history)."""
    final = float(np.atleast_1d(settlement)[-1])
    return sigma0 * H / final


def _half_time(t, settlement, frac=0.5):
    """First time the settlement reaches frac of its final value (linear interpolation)."""
    target = frac * settlement[-1]
    i = int(np.argmax(settlement >= target))
    if i == 0:
        return float(t[0])
    t0, t1, s0, s1 = t[i - 1], t[i], settlement[i - 1], settlement[i]
    return float(t0 + (target - s0) * (t1 - t0) / (s1 - s0)) if s1 != s0 else float(t1)


@dataclass
class FitResult:
    M: float
    K: Optional[float]  # None when mu is unknown and K was fitted (then only c_v is known)
    c_v: float
    a: float
    b: float
    rms_error: float  # rms misfit relative to the final settlement
    fitted_K: bool
    success: bool
    message: str
    n_modes: int
    curve: np.ndarray = field(repr=False)

    def to_dict(self, curve=False) -> Dict:
        d = {k: getattr(self, k) for k in ("M", "K", "c_v", "a", "b", "rms_error", "fitted_K", "success",
                                           "message", "n_modes")}
        if curve:
            d["curve"] = self.curve.tolist()
        return d


def fit_modulus(t, settlement, sigma0, H, mu, porosity, rho_s, rho_f, K=None, t_ramp=0.0):
    """Least-squares fit of M (= E_b) to a simulated top-settlement history.

    With K given the consolidation coefficient is tied to M (c_v = K M/mu) and only M is fitted;
    otherwise M and c_v are fitted together and K = c_v mu/M (None if mu is None). Inertia enters
    when porosity, rho_s and rho_f are all given (a = rho_eff/M), else a = 0 (Terzaghi).
    Settlement is positive for compression.
    """
    t = np.asarray(t, float)
    s = np.asarray(settlement, float)
    if t.shape != s.shape or t.size < 3:
        raise ValueError("t and settlement must be equal-length histories of at least 3 samples")
    final = s[-1]
    if not final > 0:
        raise ValueError("the final settlement must be positive (compression)")
    if K is not None and mu is None:
        raise ValueError("fitting with a given K needs the viscosity mu")
    M0 = sigma0 * H / final
    if K is None:
        t50 = max(_half_time(t, s) - 0.5 * max(t_ramp or 0.0, 0.0), 1e-12 * max(t[-1], 1.0))
        cv0 = T50 * H * H / t50
    a_fixed_modes = default_modes(H, _a_coefficient(M0, porosity, rho_s, rho_f), 1.0 / (K * M0 / mu)
                                  if K is not None else 1.0 / cv0)
    n_modes = max(a_fixed_modes, 400)

    def model(p):
        M = M0 * math.exp(p[0])
        cv = K * M / mu if K is not None else cv0 * math.exp(p[1])
        a = _a_coefficient(M, porosity, rho_s, rho_f)
        return column_top_settlement(t, sigma0, H, M, a, 1.0 / cv, t_ramp=t_ramp, n_modes=n_modes), M, cv, a

    def resid(p):
        return (model(p)[0] - s) / final

    p0 = np.zeros(1 if K is not None else 2)
    sol = optimize.least_squares(resid, p0, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    curve, M, cv, a = model(sol.x)
    K_out = K if K is not None else (cv * mu / M if mu is not None else None)
    return FitResult(M=M, K=K_out, c_v=cv, a=a, b=1.0 / cv, rms_error=prediction_rms_error(s, curve),
                     fitted_K=K is None, success=bool(sol.success), message=str(sol.message), n_modes=n_modes,
                     curve=curve)


# --- run directories -------------------------------------------------------------------------------

class ColumnError(ValueError):
    """column.csv is missing, malformed or lacks a needed column."""


def read_column(directory, required=REQUIRED_COLUMNS):
    """Reads DIR/column.csv into {name: float array}; raises ColumnError naming the file and column."""
    path = os.path.join(directory, CSV_FILE)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except FileNotFoundError as exc:
        raise ColumnError(f"{path}: not found") from exc
    rows = [r for r in rows if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ColumnError(f"{path}: empty")
    header = [h.strip() for h in rows[0]]
    for name in required:
        if name not in header:
            raise ColumnError(f"{path}: no column '{name}' (has: {', '.join(header)})")
    try:
        data = np.array([[float(v) for v in r] for r in rows[1:]], float)
    except ValueError as exc:
        raise ColumnError(f"{path}: non-numeric entry ({exc})") from exc
    if data.ndim != 2 or data.shape[0] < 3 or data.shape[1] != len(header):
        raise ColumnError(f"{path}: needs at least 3 complete rows of {len(header)} columns")
    return {h: data[:, i] for i, h in enumerate(header)}


def layer_columns(columns):
    """The layer_K columns in order of K."""
    found = sorted((int(m.group(1)), name) for name in columns for m in [LAYER_PATTERN.match(name)] if m)
    return [name for _, name in found]


def settlement_history(columns, load_start=0.0):
    """(t, settlement) from the run's columns: time measured from the load start, top displacement
    oriented so the final value is positive (compression), measured from its value at the load start."""
    t = columns[COL_TIME] - load_start
    u = columns[COL_TOP]
    keep = t >= 0.0
    t, u = t[keep], u[keep]
    u = u - u[0] if t[0] == 0.0 else u
    if u[-1] < 0:
        u = -u
    return t, u


def _get(derived, key, required=False, path=""):
    v = derived.get(key)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        if required:
            raise KeyError(f"{path}: derived value '{key}' is missing (has: {', '.join(derived) or 'none'})")
        return None
    return float(v)


def analyse_run(directory, write=True):
    """Figures of a `compression` run: eb, eavg, fit_rms_error, prediction_rms_error, consolidation_time.

    Returns a dict with 'figures' and the inputs and fitted curves; writes DIR/consolidation.json when
    write is true. K is taken from the summary when present (else fitted with M); the prediction
    (m_static with that K) is skipped, with a note, when either is absent.
    """
    summary = load_summary(directory)
    derived = dict(summary.options)
    derived.update(summary.derived)
    path = summary.path
    H = _get(derived, KEY_HEIGHT, True, path)
    sigma0 = abs(_get(derived, KEY_SIGMA0, True, path))
    mu = _get(derived, KEY_VISCOSITY)
    porosity = _get(derived, KEY_POROSITY)
    rho_s = _get(derived, KEY_RHO_S)
    rho_f = _get(derived, KEY_RHO_F)
    K = _get(derived, KEY_PERMEABILITY)
    m_static = _get(derived, KEY_M_STATIC)
    t_ramp = _get(derived, KEY_RAMP) or 0.0
    load_start = _get(derived, KEY_LOAD_START) or 0.0
    notes = []
    if None in (porosity, rho_s, rho_f):
        notes.append(f"no inertia: one of {KEY_POROSITY}, {KEY_RHO_S}, {KEY_RHO_F} is missing")
    if K is not None and mu is None:
        notes.append(f"{KEY_PERMEABILITY} ignored: {KEY_VISCOSITY} is missing")
        K = None

    columns = read_column(directory)
    t, s = settlement_history(columns, load_start)
    fit = fit_modulus(t, s, sigma0, H, mu, porosity, rho_s, rho_f, K=K, t_ramp=t_ramp)
    t_c = H * H / fit.c_v
    figures = {
        "eb": fit.M,
        "eavg": e_avg(sigma0, H, s),
        "fit_rms_error": fit.rms_error,
        "prediction_rms_error": None,
        "consolidation_time": t_c,
        "run_time_factor": float(t[-1] / t_c),
        "c_v": fit.c_v,
    }
    if fit.fitted_K and fit.K is not None:
        figures["k_fitted"] = fit.K
    pred = None
    if K is not None and m_static is not None:
        pred = prediction(t, sigma0, H, m_static, K, mu, porosity, rho_s, rho_f, t_ramp=t_ramp)
        figures["prediction_rms_error"] = prediction_rms_error(s, pred)
    else:
        notes.append(f"prediction skipped: needs {KEY_PERMEABILITY}, {KEY_M_STATIC} and {KEY_VISCOSITY}")
    if figures["run_time_factor"] < 1.0:
        notes.append(f"run ends at T = {figures['run_time_factor']:.3g} < 1: E_avg is not the drained modulus")
    result = {
        "figures": figures,
        "fit": fit.to_dict(),
        "inputs": {KEY_HEIGHT: H, KEY_SIGMA0: sigma0, KEY_VISCOSITY: mu, KEY_POROSITY: porosity,
                   KEY_RHO_S: rho_s, KEY_RHO_F: rho_f, KEY_PERMEABILITY: K, KEY_M_STATIC: m_static,
                   KEY_RAMP: t_ramp, KEY_LOAD_START: load_start},
        "notes": notes,
        "references": "de Boer, Ehlers & Liu (1993); Terzaghi (1923)",
    }
    if write:
        with open(os.path.join(directory, RESULT_FILE), "w", encoding="utf-8") as fh:
            json.dump(_json_clean(result), fh, indent=2)
    result["t"] = t
    result["settlement"] = s
    result["fitted"] = fit.curve
    result["predicted"] = pred
    result["columns"] = columns
    return result


def _json_clean(obj):
    if isinstance(obj, dict):
        return {k: _json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def format_figures(result) -> str:
    lines = []
    for name, value in result["figures"].items():
        lines.append(f"  {name:24s} {'-' if value is None else f'{value:.6g}'}")
    lines += [f"  note: {n}" for n in result["notes"]]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m lbfe.consolidation",
                                 description="Fit E_b to a compression run's top-settlement history.")
    ap.add_argument("directory")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)
    try:
        result = analyse_run(args.directory)
    except (ColumnError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(_json_clean({"figures": result["figures"], "notes": result["notes"]}), indent=2))
    else:
        print(f"{args.directory}:")
        print(format_figures(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
