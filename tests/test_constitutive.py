"""Constitutive laws against their definitions in the paper's Methods."""

import numpy as np
import pytest

from fiber.model.constitutive import (
    desmin_extension,
    desmin_extension_curve,
    force_velocity,
    force_velocity_w,
    length_tension,
    length_tension_curve,
    passive_tension,
    solve_contractile,
)
from fiber.model.params import Params

D = Params().derived()
PTS, VALS = np.array(D.lt_points_um), np.array(D.lt_values)
VMAX, A, GMAX, KAPPA = D.vmax_um_per_s, 0.2, 1.8, D.fv_kappa


@pytest.mark.parametrize("sl, expected", [
    (1.0, 0.0), (1.27, 0.0), (1.68, 0.72), (2.1, 1.0), (2.3, 1.0), (2.45, 1.0), (3.9, 0.0), (4.5, 0.0),
    (1.475, 0.36), (3.175, 0.5),
])
def test_length_tension_breakpoints(sl, expected):
    assert length_tension(sl, PTS, VALS)[0] == pytest.approx(expected, abs=1e-12)
    assert length_tension_curve(sl, PTS, VALS) == pytest.approx(expected, abs=1e-12)


def test_length_tension_slope_on_descending_limb():
    assert length_tension(3.0, PTS, VALS)[1] == pytest.approx(-1 / (3.9 - 2.45))


def test_hill_shortening_branch():
    # (F + a)(v + b) = (P0 + a) b with a/P0 = b/Vmax = 0.2, in units of P0 and Vmax
    for u in [0.0, 0.1, 0.3, 0.7, 0.99]:
        g = force_velocity(-u * VMAX, VMAX, A, GMAX, KAPPA)[0]
        assert (g + 0.2) * (u + 0.2) == pytest.approx(1.2 * 0.2)
    assert force_velocity(-VMAX, VMAX, A, GMAX, KAPPA)[0] == 0.0
    assert force_velocity(-2 * VMAX, VMAX, A, GMAX, KAPPA)[0] == 0.0


def test_force_velocity_continuous_and_six_times_steeper_lengthening():
    eps = 1e-7 * VMAX
    short = force_velocity(-eps, VMAX, A, GMAX, KAPPA)
    length = force_velocity(eps, VMAX, A, GMAX, KAPPA)
    assert short[0] == pytest.approx(1.0, abs=1e-5) and length[0] == pytest.approx(1.0, abs=1e-5)
    assert force_velocity(0.0, VMAX, A, GMAX, KAPPA)[0] == 1.0
    assert length[1] / short[1] == pytest.approx(6.0, rel=1e-5)
    # analytic derivative matches a finite difference
    v, h = 0.3 * VMAX, 1e-6
    fd = (force_velocity(v + h, VMAX, A, GMAX, KAPPA)[0] - force_velocity(v - h, VMAX, A, GMAX, KAPPA)[0]) / (2 * h)
    assert force_velocity(v, VMAX, A, GMAX, KAPPA)[1] == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize("w", [-0.95, -0.5, -0.1, -1e-4, 1e-4, 0.1, 0.5, 0.95])
def test_force_velocity_in_reduced_velocity(w):
    """The law in w = v / Vmax, as the CE solve evaluates it: the definitions of both branches
    (Hill's hyperbola, M-2's lengthening hyperbola), its slope against a finite difference, and
    force_velocity(v) = the same law at v / Vmax with dg/dv = (dg/dw) / Vmax."""
    g, dg_dw = force_velocity_w(w, A, GMAX, KAPPA)
    defined = ((1.0 + w) / (1.0 - w / A) if w < 0.0
               else GMAX - (GMAX - 1.0) * (1.0 - w) / (1.0 + KAPPA * w))
    assert g == pytest.approx(defined, rel=1e-14)
    step = 1e-7
    fd = (force_velocity_w(w + step, A, GMAX, KAPPA)[0]
          - force_velocity_w(w - step, A, GMAX, KAPPA)[0]) / (2 * step)
    assert dg_dw == pytest.approx(fd, rel=1e-6)
    g_v, dg_dv = force_velocity(w * VMAX, VMAX, A, GMAX, KAPPA)
    assert g_v == pytest.approx(g, rel=1e-14) and dg_dv * VMAX == pytest.approx(dg_dw, rel=1e-14)


def test_lengthening_reaches_max_at_vmax():
    assert force_velocity(VMAX, VMAX, A, GMAX, KAPPA)[0] == pytest.approx(1.8)
    assert force_velocity(3 * VMAX, VMAX, A, GMAX, KAPPA)[0] == pytest.approx(1.8)
    g = [force_velocity(w * VMAX, VMAX, A, GMAX, KAPPA)[0] for w in np.linspace(0, 1, 50)]
    assert np.all(np.diff(g) > 0)


def test_desmin_geometry_eq1():
    L = 0.019
    x = np.linspace(-0.5, 0.5, 101)
    f = desmin_extension_curve(x, L)
    assert np.allclose(f, -desmin_extension_curve(-x, L))  # odd
    small = np.array([1e-4, 1e-3, 2e-3])
    assert np.allclose(desmin_extension_curve(small, L), small ** 3 / (2 * L * L), rtol=2e-2)
    assert desmin_extension_curve(10.0, L) == pytest.approx(10.0 - L, rel=1e-4)  # ~ x - L far out
    # longitudinal component of the tension of a filament of length sqrt(L^2 + x^2)
    xx = 0.1
    assert desmin_extension(xx, L)[0] == pytest.approx((np.hypot(L, xx) - L) * xx / np.hypot(L, xx))


def test_passive_tension_eq3():
    pt, dpt = passive_tension(3.0, 2.0, 5.5, 0.5)
    assert pt == pytest.approx(2.0 * np.exp(-5.0))
    assert dpt == pytest.approx(pt / 0.5)


@pytest.mark.parametrize("length, hist, h, p_act", [
    (3.0, 2.99, 2e-3, 80.0), (2.5, 2.49, 1e-2, 104.0), (2.0, 2.05, 1e-3, 50.0), (3.0, 3.0, 1e-4, 1.0),
    (2.2, 2.15, 5e-3, 104.0), (3.0, 3.1, 1e-3, 104.0),
])
def test_contractile_solve_satisfies_its_equation(length, hist, h, p_act):
    s = D.se_stiffness_nN_per_um
    lce, force, tangent = solve_contractile(length, hist, h, p_act, s, PTS, VALS, VMAX, A, GMAX, KAPPA, hist)
    lt = length_tension(lce, PTS, VALS)[0]
    g = force_velocity((lce - hist) / h, VMAX, A, GMAX, KAPPA)[0]
    assert force == pytest.approx(s * (length - lce), abs=1e-9)
    assert force == pytest.approx(p_act * lt * g, abs=1e-6)
    # the consistent tangent is the derivative of the SE force with respect to SL
    d = 1e-7
    fp = solve_contractile(length + d, hist, h, p_act, s, PTS, VALS, VMAX, A, GMAX, KAPPA, hist)[1]
    fm = solve_contractile(length - d, hist, h, p_act, s, PTS, VALS, VMAX, A, GMAX, KAPPA, hist)[1]
    assert tangent == pytest.approx((fp - fm) / (2 * d), rel=1e-3, abs=1e-3)


def test_inactive_contractile_element_carries_no_force():
    lce, force, tangent = solve_contractile(2.5, 2.4, 1e-3, 0.0, 1e4, PTS, VALS, VMAX, A, GMAX, KAPPA, 2.4)
    assert (lce, force, tangent) == (2.5, 0.0, 0.0)
