"""Numerics against independent oracles: banded Cholesky vs LAPACK, every tangent vs central
finite differences, the assembled Newton matrix vs the finite-difference Jacobian, and the
default integrator vs the paper scheme on the paper's 10 x 200 mesh (N-1..N-4)."""

import numpy as np
import pytest
from scipy.linalg import cholesky_banded, solveh_banded

import fiber
from fiber.mesh import build
from fiber.model.constitutive import (
    desmin_extension,
    force_velocity,
    length_tension,
    passive_tension,
    solve_contractile,
)
from fiber.numerics.kernels import advance_contractile, assemble_implicit, elastic_forces
from fiber.numerics.linalg.banded import PAPER_BANDWIDTH, add_spring, cholesky, solve

# --- banded Cholesky (storage ab[i, d] = M[i + d, i], the transpose of LAPACK's lower form) ---


def _random_banded_spd(n, bw, rng):
    m = np.zeros((n, n))
    for d in range(1, min(bw, n - 1) + 1):
        off = rng.uniform(-1.0, 1.0, n - d)
        m += np.diag(off, -d) + np.diag(off, d)
    # diagonal dominance makes it SPD; the spread of the diagonal makes pivots differ
    m += np.diag(np.abs(m).sum(axis=1) + rng.uniform(0.01, 10.0, n))
    return m


def _to_ours(m, bw):
    n = m.shape[0]
    ab = np.zeros((n, bw + 1))
    for d in range(min(bw, n - 1) + 1):
        ab[: n - d, d] = np.diag(m, -d)
    return ab


@pytest.mark.parametrize("n, bw", [(1, 0), (7, 0), (6, 1), (40, 3), (100, 12), (13, 12), (5, 12)])
def test_banded_cholesky_and_solve_match_lapack(n, bw):
    rng = np.random.default_rng(100 * n + bw)
    m = _random_banded_spd(n, bw, rng)
    ab = _to_ours(m, bw)
    # LAPACK lower band form: lower[d, i] = M[i + d, i], at most n - 1 subdiagonals
    lapack_lower = ab.T[: min(bw, n - 1) + 1].copy()
    factor = cholesky_banded(lapack_lower, lower=True)
    assert cholesky(ab) == -1
    width = factor.shape[0]
    np.testing.assert_array_equal(ab[:, width:], 0.0)  # diagonals beyond the matrix stay empty
    valid = np.arange(n)[:, None] + np.arange(width)[None, :] < n  # entries inside the matrix
    ours = ab[:, :width].copy()
    ours[:, 0] = 1.0 / ours[:, 0]  # the factor keeps 1 / L[j, j] in place of the diagonal
    np.testing.assert_allclose(ours[valid], factor.T[valid], rtol=1e-12, atol=1e-13)
    for k in range(3):
        b = rng.normal(size=n) * 10.0 ** k
        expected = solveh_banded(lapack_lower, b, lower=True)
        got = b.copy()
        solve(ab, got)
        np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-12 * np.abs(expected).max())
        np.testing.assert_allclose(m @ got, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())


@pytest.mark.parametrize("n", [30, 200])
def test_the_paper_bandwidth_factor_and_solve_are_the_general_loops_bit_for_bit(n):
    """Bandwidth 12 (the paper's sheet) runs copies compiled with the width as a constant; the
    same matrix stored with one more (empty) diagonal takes the general loops."""
    rng = np.random.default_rng(n)
    m = _random_banded_spd(n, PAPER_BANDWIDTH, rng)
    fixed, general = _to_ours(m, PAPER_BANDWIDTH), _to_ours(m, PAPER_BANDWIDTH + 1)
    assert cholesky(fixed) == cholesky(general) == -1
    np.testing.assert_array_equal(fixed, general[:, :-1])
    np.testing.assert_array_equal(general[:, -1], 0.0)
    b = rng.normal(size=n)
    x_fixed, x_general = b.copy(), b.copy()
    solve(fixed, x_fixed)
    solve(general, x_general)
    np.testing.assert_array_equal(x_fixed, x_general)


@pytest.mark.parametrize("bw", [3, PAPER_BANDWIDTH])
@pytest.mark.parametrize("bad", [0, 3, 17])
def test_banded_cholesky_reports_the_first_failing_column(bad, bw):
    """Indefinite matrices with a positive diagonal: the returned column is the first leading
    minor that is not positive definite."""
    rng = np.random.default_rng(bad)
    m = _random_banded_spd(20, bw, rng)
    if bad == 0:
        m[0, 0] = -1.0
    else:  # half the Schur complement: positive, but the leading minor is indefinite
        top = m[:bad, :bad]
        m[bad, bad] = 0.5 * m[bad, :bad] @ np.linalg.solve(top, m[:bad, bad])
        assert m[bad, bad] > 0
    minors = [np.linalg.eigvalsh(m[: k + 1, : k + 1]).min() > 0 for k in range(20)]
    assert cholesky(_to_ours(m, bw)) == minors.index(False) == bad


def test_add_spring_is_the_dense_stencil():
    n, bw = 8, 3
    ab = np.zeros((n, bw + 1))
    dense = np.zeros((n, n))
    for a, b, k in [(0, 1, 2.0), (5, 2, 0.5), (4, 7, 3.0), (1, 1 + bw, 1.5)]:
        add_spring(ab, a, b, k)
        e = np.zeros(n)
        e[a], e[b] = 1.0, -1.0
        dense += k * np.outer(e, e)
    np.testing.assert_array_equal(ab, _to_ours(dense, bw))


# --- element tangents vs central finite differences ------------------------------------------

D = fiber.Params().derived()
PTS, VALS = np.array(D.lt_points_um), np.array(D.lt_values)
VMAX, HILL_A, GMAX, KAPPA = D.vmax_um_per_s, 0.2, 1.8, D.fv_kappa
S = D.se_stiffness_nN_per_um


def _central(f, x, step):
    return (f(x + step) - f(x - step)) / (2.0 * step)


@pytest.mark.parametrize("length_um, p_nN, m_um, lam_um", [
    (2.2, 133.2, 5.5, 0.5), (3.0, 13.0, 5.5, 0.47), (5.0, 133.2, 5.5, 0.52), (2.45, 44.6, 2.45, 0.5),
    (7.0, 1.0, 5.5, 0.05),
])
def test_passive_tension_tangent(length_um, p_nN, m_um, lam_um):
    step = 1e-6 * lam_um
    fd = _central(lambda v: passive_tension(v, p_nN, m_um, lam_um)[0], length_um, step)
    assert passive_tension(length_um, p_nN, m_um, lam_um)[1] == pytest.approx(fd, rel=1e-7)


# one point on every linear piece and outside, at least 1e-3 um from a kink
@pytest.mark.parametrize("length_um", [1.0, 1.4, 1.9, 2.3, 2.7, 3.5, 3.89, 4.5])
def test_length_tension_tangent(length_um):
    fd = _central(lambda v: length_tension(v, PTS, VALS)[0], length_um, 1e-5)
    assert length_tension(length_um, PTS, VALS)[1] == pytest.approx(fd, rel=1e-8, abs=1e-10)


# shortening (w < 0) and lengthening (w > 0), away from w = 0 and from the flat parts |w| >= 1
@pytest.mark.parametrize("w", [-0.95, -0.6, -0.2, -0.01, 0.01, 0.1, 0.5, 0.9, 1.5, -1.5])
def test_force_velocity_tangent(w):
    v = w * VMAX
    step = 1e-6 * VMAX
    fd = _central(lambda u: force_velocity(u, VMAX, HILL_A, GMAX, KAPPA)[0], v, step)
    analytic = force_velocity(v, VMAX, HILL_A, GMAX, KAPPA)[1]
    assert analytic == pytest.approx(fd, rel=1e-7, abs=1e-12)
    if abs(w) < 1.0:
        assert analytic > 0.0


@pytest.mark.parametrize("x_um", [-0.5, -0.03, -0.002, 0.0, 0.001, 0.019, 0.05, 0.3, 2.0])
def test_desmin_extension_tangent(x_um):
    rest = D.desmin_rest_um
    fd = _central(lambda v: desmin_extension(v, rest)[0], x_um, 1e-7)
    assert desmin_extension(x_um, rest)[1] == pytest.approx(fd, rel=1e-6, abs=1e-9)


# (SL, CE history, step h_eff, P(t)): shortening and lengthening, plateau, both limbs, early ramp
CE_STATES = [
    (3.0, 2.99, 2e-3, 80.0), (3.0, 3.01, 2e-3, 80.0), (2.3, 2.31, 1e-2, 132.0),
    (2.3, 2.29, 1e-2, 132.0), (1.9, 1.905, 1e-3, 60.0), (3.5, 3.45, 5e-3, 132.0),
    (2.6, 2.6, 1e-4, 5.0), (2.6, 2.6 - 0.8 * 8.8 * 1e-3, 1e-3, 132.0), (3.2, 3.1, 1e-3, 132.0),
]


@pytest.mark.parametrize("length_um, hist_um, h_s, p_act_nN", CE_STATES)
def test_condensed_contractile_tangent(length_um, hist_um, h_s, p_act_nN):
    """dF/dL of the CE condensed against its SE (at fixed history) vs FD of F(L)."""
    def force(sl):
        return solve_contractile(sl, hist_um, h_s, p_act_nN, S, PTS, VALS, VMAX, HILL_A, GMAX,
                                 KAPPA, hist_um)[1]
    lce, f, df = solve_contractile(length_um, hist_um, h_s, p_act_nN, S, PTS, VALS, VMAX, HILL_A,
                                   GMAX, KAPPA, hist_um)
    assert f > 0.0
    fd = _central(force, length_um, 1e-7)
    assert df == pytest.approx(fd, rel=1e-5)
    assert df < S  # the CE softens the SE (on the descending limb beyond Vmax even below 0)
    # and the SE's share of the tangent is how the CE length follows (advance_contractile)
    def ce_length(sl):
        return solve_contractile(sl, hist_um, h_s, p_act_nN, S, PTS, VALS, VMAX, HILL_A, GMAX,
                                 KAPPA, hist_um)[0]
    assert 1.0 - df / S == pytest.approx(_central(ce_length, length_um, 1e-7), rel=1e-5, abs=1e-9)


# --- the assembled Newton matrix vs the finite-difference Jacobian -----------------------------

SMALL = fiber.Params(n_myofibrils=3, n_sarcomeres=6)


def _active_state(seed=4):
    """A 3 x 6 fiber with every desmin link, displaced off equilibrium so every element
    (tendons, PVEs, CEs both lengthening and shortening, desmin sheared) carries a tangent."""
    rng = np.random.default_rng(seed)
    mask = np.ones((SMALL.n_myofibrils + 1, SMALL.n_sarcomeres - 1), bool)
    mesh, init = build(SMALL, mask, 2.6, np.random.default_rng(seed))
    x_hist = init.x.T.ravel().copy()
    lce_hist = np.tile(init.sl, SMALL.n_myofibrils) - 0.01
    x = x_hist + rng.uniform(-0.04, 0.04, x_hist.size)
    grips_hist = init.grips.copy()
    grips = grips_hist + np.array([-0.03, 0.05])
    return mesh, x, x_hist, grips, grips_hist, lce_hist


def _assemble(mesh, x, x_hist, grips, grips_hist, lce_hist, h, p_act):
    n = x.size
    res, ab = np.zeros(n), np.zeros((n, mesh.nrow + 1))
    lce = lce_hist.copy()
    assemble_implicit(x, x_hist, grips, grips_hist, lce_hist, lce, h, p_act, np.ones(lce.size), mesh,
                      res, ab, np.zeros(0), False, np.zeros(lce.size))
    return res, ab, lce


def _dense(ab):
    n, bw = ab.shape[0], ab.shape[1] - 1
    m = np.zeros((n, n))
    for d in range(bw + 1):
        idx = np.arange(n - d)
        m[idx + d, idx] = ab[: n - d, d]
        m[idx, idx + d] = ab[: n - d, d]
    return m


def _residual_by_hand(mesh, x, x_hist, grips, grips_hist, lce, h):
    """Net nodal force minus viscous force, written out element by element (numpy)."""
    nrow, n_el = mesh.nrow, mesh.n_elem
    pos, hist = x.reshape(n_el + 1, nrow).T, x_hist.reshape(n_el + 1, nrow).T  # (rows, nodes)
    force = np.zeros_like(pos)
    left, left_h = pos[:, 0] - grips[0], hist[:, 0] - grips_hist[0]
    right, right_h = grips[1] - pos[:, -1], grips_hist[1] - hist[:, -1]
    force[:, 0] -= mesh.t_k * (left - mesh.t_rest) + mesh.t_c * (left - left_h) / h
    force[:, -1] += mesh.t_k * (right - mesh.t_rest) + mesh.t_c * (right - right_h) / h
    length, length_h = np.diff(pos, axis=1), np.diff(hist, axis=1)
    tension = mesh.p * np.exp((length - mesh.m[:, None]) / mesh.lam)
    tension += mesh.lin_k[:, None] * (length - mesh.lin_rest)
    tension += mesh.c[:, None] * (length - length_h) / h
    myo = mesh.ce_row >= 0
    tension[myo] += np.maximum(0.0, mesh.s * (length[myo] - lce.reshape(-1, n_el)))
    force[:, :-1] += tension
    force[:, 1:] -= tension
    out = force.T.ravel()
    links = mesh.links
    ext = x[links.b] - x[links.a] - links.offset
    f = links.k * ext * (1.0 - links.rest / np.sqrt(links.rest ** 2 + ext ** 2))
    np.add.at(out, links.a, f)
    np.add.at(out, links.b, -f)
    return out


@pytest.mark.parametrize("p_act_nN", [0.0, 60.0, 132.0])
def test_assembled_matrix_is_the_jacobian_of_the_residual(p_act_nN):
    """``ab`` = A/h + K must be -d res/dx with every CE re-solved (condensed) at each x."""
    mesh, x, x_hist, grips, grips_hist, lce_hist = _active_state()
    h = 2e-3
    res, ab, lce = _assemble(mesh, x, x_hist, grips, grips_hist, lce_hist, h, p_act_nN)
    np.testing.assert_allclose(res, _residual_by_hand(mesh, x, x_hist, grips, grips_hist, lce, h),
                               rtol=1e-12, atol=1e-9)
    # the state exercises every contribution
    links = mesh.links
    assert links.a.size == (SMALL.n_myofibrils + 1) * (SMALL.n_sarcomeres - 1)
    shear = np.abs(x[links.b] - x[links.a])
    assert shear.max() > 2 * links.rest[0]
    if p_act_nN > 0:  # most CEs loaded, some lengthening, some shortening
        sl = np.diff(x.reshape(mesh.n_elem + 1, mesh.nrow).T, axis=1)[mesh.ce_row >= 0].ravel()
        loaded = sl - lce > 1e-9
        assert loaded.sum() > lce.size // 2
        assert (loaded & (lce > lce_hist)).any() and (loaded & (lce < lce_hist)).any()
    n = x.size
    jac = np.zeros((n, n))
    step = 1e-6
    for j in range(n):
        xp, xm = x.copy(), x.copy()
        xp[j] += step
        xm[j] -= step
        rp = _assemble(mesh, xp, x_hist, grips, grips_hist, lce_hist, h, p_act_nN)[0]
        rm = _assemble(mesh, xm, x_hist, grips, grips_hist, lce_hist, h, p_act_nN)[0]
        jac[:, j] = -(rp - rm) / (2 * step)
    matrix = _dense(ab)
    np.testing.assert_allclose(matrix, jac, rtol=2e-6, atol=1e-4)
    # lateral neighbours are coupled by desmin only: those entries must match on their own
    lateral = matrix[links.a, links.b]
    assert np.abs(lateral).max() > 0.5 * links.k[0]
    np.testing.assert_allclose(lateral, jac[links.a, links.b], rtol=1e-6, atol=1e-7)
    # and the CE share of the longitudinal entries: remove the passive and viscous parts
    if p_act_nN > 0:
        a = mesh.nrow + 2  # row 2, node 1 -> node 2 (element 1)
        b = a + mesh.nrow
        length = x[b] - x[a]
        passive = passive_tension(length, mesh.p[2, 1], mesh.m[2], mesh.lam[2, 1])[1]
        ce = -matrix[a, b] - passive - mesh.c[2] / h
        fd_ce = -jac[a, b] - passive - mesh.c[2] / h
        assert abs(ce) > 1.0
        assert ce == pytest.approx(fd_ce, rel=1e-5)


def test_ce_lengths_follow_a_node_update_to_second_order():
    """advance_contractile moves each CE along dLce/dL: against solving every CE afresh at the
    updated nodes its error must shrink as |dx|^2 (a wrong slope leaves a first-order error)."""
    mesh, x, x_hist, grips, grips_hist, lce_hist = _active_state(seed=6)
    h = 2e-3
    n = x.size
    res, ab = np.zeros(n), np.zeros((n, mesh.nrow + 1))
    lce, dlce = lce_hist.copy(), np.zeros(lce_hist.size)
    assemble_implicit(x, x_hist, grips, grips_hist, lce_hist, lce, h, 100.0, np.ones(lce.size), mesh,
                      res, ab, np.zeros(0), False, dlce)
    direction = np.random.default_rng(7).normal(size=n)
    errors, moved = [], []
    for size in (1e-4, 1e-5):
        dx = size * direction
        linear = lce.copy()
        advance_contractile(dx, dlce, mesh, linear)
        exact = _assemble(mesh, x + dx, x_hist, grips, grips_hist, lce_hist, h, 100.0)[2]
        errors.append(np.abs(linear - exact).max())
        moved.append(np.abs(exact - lce).max())
    assert moved[1] > 1e-6  # the CEs do move with the nodes
    assert errors[1] < 1e-2 * moved[1]  # near v = 0 the FV curvature is large (kappa)
    assert errors[1] < errors[0] / 30  # second order: 100x for 10x smaller


def test_elastic_forces_is_the_residual_without_viscosity():
    """The paper scheme's right-hand side equals the implicit residual at h -> infinity."""
    mesh, x, x_hist, grips, grips_hist, lce_hist = _active_state(seed=5)
    _, _, lce = _assemble(mesh, x, x_hist, grips, grips_hist, lce_hist, 2e-3, 100.0)
    forces = np.zeros_like(x)
    elastic_forces(x, grips, lce, mesh, forces)
    by_hand = _residual_by_hand(mesh, x, x, grips, grips, lce, 1.0)
    np.testing.assert_allclose(forces, by_hand, rtol=1e-12, atol=1e-9)


# --- default integrator vs the paper scheme on the paper's 10 x 200 mesh (N-3) ---------------
# The paper scheme takes 0.01 ms steps (0.1-0.25 ms of wall time each at 10 x 200): the passive
# stretch from 4.2 um, through the stiff range of the ECM's law up to ~400 kPa, costs ~20 s (from
# 2.2 um four times that; the whole stretch is compared on the 4 x 20 fiber,
# tests/test_integrators.py), a fixed-end run with the activation cut from 2.5 s to 0.5 s ~50 s
# (at 0.5 s the stress is 12 % below its 2.5 s value and the stagger 50 % above its 10 ms value).
# Tolerances (N-3): the fixed-end stress within 0.01 %, the stress trace past the steep start of
# the Eq 9 ramp within 0.05 % (measured 0.036 %; atol_um = 5e-5 exceeds it), stagger within 1 %.

PAPER_MESH = fiber.Params()


def _both(protocol, desmin):
    return {name: fiber.simulate(protocol, PAPER_MESH, desmin, seed=1, integrator=name)
            for name in ("paper", "default")}


def _assert_stagger_agrees(ours, ref, rel):
    """Mean stagger at every sample and per Z-disk at every stagger snapshot, within ``rel``."""
    np.testing.assert_allclose(ours.time_series.mean_stagger_um, ref.time_series.mean_stagger_um,
                               rtol=rel, atol=rel * ref.time_series.mean_stagger_um.max())
    scale = ref.stagger.stagger_um.abs().max()
    np.testing.assert_allclose(ours.stagger.stagger_um, ref.stagger.stagger_um, rtol=0,
                               atol=rel * scale)


@pytest.mark.slow
def test_default_agrees_with_paper_scheme_10x200_passive_stretch():
    runs = _both(fiber.PassiveStretch(sl_start_um=4.2), fiber.Desmin())
    ref, ours = runs["paper"], runs["default"]
    assert ours.summary["final_mean_sl_um"] == pytest.approx(ref.summary["final_mean_sl_um"], abs=1e-5)
    stress, stress_ref = ours.time_series.stress_kPa, ref.time_series.stress_kPa
    assert stress_ref.iloc[-1] > 100.0
    np.testing.assert_allclose(stress, stress_ref, rtol=1e-4, atol=1e-4 * stress_ref.max())
    _assert_stagger_agrees(ours, ref, 1e-2)


@pytest.mark.slow
def test_default_agrees_with_paper_scheme_10x200_partial_desmin_fixed_end():
    runs = _both(fiber.FixedEnd(activation_duration_s=0.5), fiber.Desmin(fraction=0.5, placement="ecm"))
    ref, ours = runs["paper"], runs["default"]
    assert ours.summary["fixed_end_stress_kPa"] == pytest.approx(ref.summary["fixed_end_stress_kPa"],
                                                                  rel=1e-4)
    ts, ts_ref = ours.time_series, ref.time_series
    late = (ts_ref.t_activation_s >= 0.05).to_numpy()  # past the steep start of the Eq 9 ramp
    np.testing.assert_allclose(ts.stress_kPa[late], ts_ref.stress_kPa[late], rtol=5e-4)
    _assert_stagger_agrees(ours, ref, 1e-2)
    assert ref.summary["final_mean_stagger_um"] > 0.05
    assert ours.summary["n_steps"] * 100 < ref.summary["n_steps"]
