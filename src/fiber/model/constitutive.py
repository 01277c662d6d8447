"""Constitutive laws of the sarcomere, ECM and desmin elements (Methods of the paper).

Each law is a compiled scalar kernel returning ``(value, derivative)`` so the implicit
integrator gets exact tangents; the ``*_curve`` wrappers evaluate them over numpy arrays for
tests and figures. Internal units: um, s, nN.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_JIT = dict(cache=True, nogil=True, fastmath=False)


@njit(**_JIT)
def length_tension(length_um, pts, vals):
    """Piecewise-linear length-tension curve (Fig 2): fraction of P0 and its slope [1/um]."""
    if length_um <= pts[0] or length_um >= pts[-1]:
        return 0.0, 0.0
    for i in range(1, pts.shape[0]):
        if length_um < pts[i]:
            slope = (vals[i] - vals[i - 1]) / (pts[i] - pts[i - 1])
            return vals[i - 1] + slope * (length_um - pts[i - 1]), slope
    return 0.0, 0.0


@njit(**_JIT)
def force_velocity(v_um_per_s, vmax, hill_a, g_max, kappa):
    """Force-velocity factor g(v) and dg/dv [s/um] (M-2).

    ``v`` is the CE lengthening velocity (negative = shortening), w = v / Vmax.
    Shortening: Hill's hyperbola with a/P0 = b/Vmax = ``hill_a``, g = 0 at and beyond Vmax.
    Lengthening: g = g_max - (g_max - 1)(1 - w)/(1 + kappa w), which is 1 at w = 0, reaches
    g_max at Vmax (flat beyond) and whose slope at w = 0 is set through ``kappa`` to the
    lengthening slope ratio times the shortening slope (see :mod:`fiber.model.params`).
    """
    g, dg_dw = force_velocity_w(v_um_per_s / vmax, hill_a, g_max, kappa)
    return g, dg_dw / vmax


@njit(**_JIT)
def force_velocity_w(w, hill_a, g_max, kappa):
    """:func:`force_velocity` of the reduced velocity w = v / Vmax: g(w) and dg/dw.

    One division per call: the CE solve evaluates it in every Newton iteration, where each
    division waits for the one before (N-2)."""
    if w >= 0.0:
        if w >= 1.0:
            return g_max, 0.0
        r = 1.0 / (1.0 + kappa * w)
        return g_max - (g_max - 1.0) * (1.0 - w) * r, (g_max - 1.0) * (1.0 + kappa) * r * r
    u = -w
    if u >= 1.0:
        return 0.0, 0.0
    inv_a = 1.0 / hill_a  # loop-invariant where the CE solve inlines this
    r = 1.0 / (1.0 + u * inv_a)
    return (1.0 - u) * r, (1.0 + inv_a) * r * r


@njit(**_JIT)
def passive_tension(length_um, p_nN, m_um, lam_um):
    """Eq 3: PT = p exp((L - m)/lambda) and its slope."""
    pt = p_nN * np.exp((length_um - m_um) / lam_um)
    return pt, pt / lam_um


def ecm_stress_curve(sl_um, params) -> np.ndarray:
    """Nominal ECM element stress [kPa] at element length(s) ``sl_um`` (M-7).

    ``"linear"``: Hookean, zero at the reference length (the fiber's initial SL) and
    ``ecm_stress_at_slmax_kPa`` at ``ecm_sl_max_um``; ``"exponential"``: the Eq 3 form through
    the same point with length constant ``ecm_lambda_um``. It evaluates the constants the mesh
    is built from (``Params.derived``), each element stress-free, or at the row's tension, at
    its own Eq 8 length.
    """
    sl = np.asarray(sl_um, float)
    d = params.derived()
    if params.ecm_model == "linear":
        return d.k_ecm_linear_nN_per_um * (sl - params.reference_sl_um) / d.area_ecm_um2
    return d.p_ecm_nN * np.exp((sl - params.ecm_sl_max_um) / params.ecm_lambda_um) / d.area_ecm_um2


def ecm_modulus_MPa(sl_um: float, params) -> float:
    """Tangent modulus of the ECM law at ``sl_um``, strain taken relative to the reference SL."""
    h = 1e-4
    ds = np.diff(ecm_stress_curve(np.array([sl_um - h, sl_um + h]), params))[0]
    return float(ds / (2 * h) * params.reference_sl_um * 1e-3)


@njit(**_JIT)
def desmin_extension(x_um, rest_um):
    """Eq 1: longitudinal component f(x) = x (1 - L / sqrt(L^2 + x^2)) and df/dx."""
    r = np.sqrt(rest_um * rest_um + x_um * x_um)
    return x_um * (1.0 - rest_um / r), 1.0 - rest_um ** 3 / (r * r * r)


@njit(**_JIT)
def solve_contractile(length_um, lce_hist, h_eff, p_act, s, pts, vals, vmax, hill_a, g_max,
                      kappa, guess):
    """Implicit (backward-difference) update of one CE in series with its SE.

    Solves s (L - Lce) = p_act LT(Lce) g((Lce - lce_hist)/h_eff) for the CE length and returns
    ``(Lce, F, dF/dL)``: the SE force and its consistent tangent with respect to the sarcomere
    length, used to condense the CE out of the nodal equations. With no active capacity, or
    shortening faster than Vmax, the CE carries no force and follows the sarcomere (Lce = L).
    """
    lo = lce_hist - h_eff * vmax
    if p_act <= 0.0 or length_um <= lo:
        return length_um, 0.0, 0.0
    # w = v / Vmax per um of CE lengthening over the step: a product in the Newton loop instead
    # of two divisions (each waits for the one before; N-2)
    w_per_um = 1.0 / (h_eff * vmax)
    hi = length_um
    if lo < lce_hist < hi:
        # The FV slope jumps at v = 0: find the branch first, then Newton is smooth on it.
        lt0 = length_tension(lce_hist, pts, vals)[0]
        if s * (length_um - lce_hist) > p_act * lt0:
            lo = lce_hist
        else:
            hi = lce_hist
    for k in range(pts.shape[0]):  # likewise at the kinks of the length-tension curve
        bp = pts[k]
        if lo < bp < hi:
            g = force_velocity_w((bp - lce_hist) * w_per_um, hill_a, g_max, kappa)[0]
            if s * (length_um - bp) > p_act * vals[k] * g:
                lo = bp
            else:
                hi = bp
    x = min(max(guess, lo), hi)
    d = -1.0  # the slope at x once Newton has converged there, else re-evaluated below
    for _ in range(100):
        lt, dlt = length_tension(x, pts, vals)
        g, dg_dw = force_velocity_w((x - lce_hist) * w_per_um, hill_a, g_max, kappa)
        res = s * (length_um - x) - p_act * lt * g
        if res > 0.0:
            lo = x
        else:
            hi = x
        dres = s + p_act * (dlt * g + lt * dg_dw * w_per_um)  # = -dres/dx
        if dres > 0.0:
            x_new = x + res / dres
            if abs(x_new - x) < 1e-10:
                # converged: Newton's error after an update dx is ~c dx^2, c ~ 1e3 /um here, so
                # after 1e-10 um it is below a length's round-off (4e-16 um;
                # N-2); the slope 1e-10 um away is the tangent (relative error ~1e-7; it only
                # steers the nodal Newton), so the laws need not be evaluated once more
                x = x_new
                d = dres
                break
            if lo < x_new <= hi:  # hi itself is the root of a CE beyond overlap (no force)
                x = x_new
                continue
        if hi - lo < 1e-12:
            break
        x = 0.5 * (lo + hi)  # bisection keeps the root bracketed
    if d < 0.0:
        lt, dlt = length_tension(x, pts, vals)
        g, dg_dw = force_velocity_w((x - lce_hist) * w_per_um, hill_a, g_max, kappa)
        d = s + p_act * (dlt * g + lt * dg_dw * w_per_um)
    force = s * (length_um - x)
    if force <= 0.0:
        return length_um, 0.0, 0.0
    return x, force, s * (1.0 - s / d) if d > 0.0 else s


# --- numpy wrappers -------------------------------------------------------------------

@njit(**_JIT)
def _fv_values(v, vmax, hill_a, g_max, kappa):
    out = np.empty_like(v)
    for i in range(v.size):
        out.flat[i] = force_velocity(v.flat[i], vmax, hill_a, g_max, kappa)[0]
    return out


def length_tension_curve(length_um, pts, vals) -> np.ndarray:
    pts = np.asarray(pts, float)
    return np.interp(np.asarray(length_um, float), pts, np.asarray(vals, float), left=0.0, right=0.0)


def force_velocity_curve(v_um_per_s, vmax, hill_a, g_max, kappa) -> np.ndarray:
    v = np.asarray(v_um_per_s, float)
    return _fv_values(np.atleast_1d(v), vmax, hill_a, g_max, kappa).reshape(v.shape)


def desmin_extension_curve(x_um, rest_um) -> np.ndarray:
    x = np.asarray(x_um, float)
    return x * (1.0 - rest_um / np.sqrt(rest_um ** 2 + x ** 2))
