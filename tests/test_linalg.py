"""The CG solve (fiber.numerics.linalg.cg) with each preconditioner against scipy and direct
solves, and the multigrid hierarchy (fiber.numerics.linalg.multigrid) (N-7).

Random structured SPD systems (rows of tridiagonal chains, links between rows of a column)
and a real Newton matrix of a small hexagonal bundle, the hierarchy's Galerkin operators
against ``P^T M P``, the V-cycle as an SPD preconditioner, and whole runs agreeing with the
banded solve.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import fiber
from fiber.mesh import build, lattice_of
from fiber.numerics.kernels import assemble_implicit
from fiber.numerics.linalg import cg, choose, multigrid, sparse

HEX19 = fiber.Params(geometry="hexagonal", n_myofibrils=19, n_sarcomeres=30)


def _structured(nrow, ncol, rng, chain=False, lateral=(0.0, 200.0), density=0.7):
    """Random SPD matrix of the mesh's structure; ``chain``: links between rows r, r+1 only
    (the planar sheet), else random row pairs per column (any pair, as coarse levels have)."""
    n = nrow * ncol
    ab = np.zeros((n, 2))
    for i in range(n - nrow):
        sparse.add_longitudinal(ab, i, nrow, rng.uniform(1e2, 1e4))
    ab[:, 0] += rng.uniform(0.1, 10, n)
    if chain:
        pairs = np.array([(r, r + 1) for r in range(nrow - 1)])
    else:
        pairs = np.array([(r, s) for r in range(nrow) for s in range(r + 1, nrow)
                          if rng.random() < 3.0 / nrow or s == r + 1])
    la, lb = [], []
    for j in range(ncol):
        for r, s in pairs:
            if rng.random() < density:
                la.append(j * nrow + r)
                lb.append(j * nrow + s)
    la, lb = np.array(la, np.int64), np.array(lb, np.int64)
    perm = rng.permutation(la.size)  # the mesh's links are not in node order
    la, lb = la[perm], lb[perm]
    lk = np.zeros(la.size)
    for i, (a, b) in enumerate(zip(la, lb)):
        sparse.add_link(ab, lk, i, a, b, rng.uniform(*lateral))
    return ab, lk, la, lb


def _csr(ab, lk, la, lb, nrow):
    n = ab.shape[0]
    i = np.arange(n - nrow)
    up = sp.coo_matrix((np.concatenate([ab[:-nrow, 1], lk]),
                        (np.concatenate([i, la]), np.concatenate([i + nrow, lb]))), shape=(n, n))
    return (sp.diags(ab[:, 0]) + up + up.T).tocsr()


def _cg(ab, lk, la, lb, nrow, b, preconditioner, rtol=1e-12, max_iter=500):
    """(solution, outcome, node) of cg.cg on a copy of b."""
    x = b.copy()
    outcome, node = cg.cg(ab, lk, la, lb, nrow, x, np.zeros((4, b.size)), rtol, max_iter,
                          preconditioner)
    return x, outcome, node


def _solve(ab, lk, la, lb, nrow, b, rtol=1e-12, **opts):
    H = multigrid.build(nrow, ab.shape[0] // nrow, la, lb, **opts)
    x, it, _ = _cg(ab, lk, la, lb, nrow, b, H, rtol)
    return x, it, H


def _scipy_preconditioner(name, ab, lk, la, lb, nrow):
    """The preconditioner ``name`` of cg.cg, set up for the matrix, and the same as a scipy
    operator applying it (the row blocks by scipy's own banded solve of each row)."""
    import scipy.linalg as sla
    n = ab.shape[0]
    if name == "rows":
        ncol = n // nrow
        bands = []
        for r in range(nrow):
            rows = r + nrow * np.arange(ncol)
            band = np.zeros((2, ncol))
            band[0] = ab[rows, 0]
            band[1, :-1] = ab[rows[:-1], 1]
            bands.append((rows, band))

        def apply(v):
            z = np.empty(n)
            for rows, band in bands:
                z[rows] = sla.solveh_banded(band, v[rows], lower=True)
            return z
        return sparse.row_blocks(n), spla.LinearOperator((n, n), matvec=apply)
    H = multigrid.build(nrow, n // nrow, la, lb, coarsest_rows=3)
    assert multigrid.setup(ab, lk, H) == -1

    def vcycle(v):
        z = np.zeros(n)
        multigrid.vcycle(H, np.array(v, float).ravel(), z)
        return z
    return H, spla.LinearOperator((n, n), matvec=vcycle)


@pytest.mark.parametrize("name", ["rows", "vcycle"])
@pytest.mark.parametrize("chain", [True, False])
def test_cg_follows_scipy_cg_with_the_same_preconditioner(name, chain):
    """Each preconditioner of the one CG loop: the iterations scipy's CG takes with the same
    preconditioner (the row blocks rebuilt from scipy's banded solve) to the same relative
    residual, and the solution of a direct solve."""
    rng = np.random.default_rng(11 + chain)
    nrow, ncol = 24, 30
    ab, lk, la, lb = _structured(nrow, ncol, rng, chain, lateral=(1e2, 5e3))
    b = rng.normal(size=nrow * ncol)
    pre, operator = _scipy_preconditioner(name, ab, lk, la, lb, nrow)
    M = _csr(ab, lk, la, lb, nrow)
    counted = []
    ref_cg, info = spla.cg(M, b, rtol=1e-8, atol=0.0, M=operator, maxiter=1000,
                           callback=lambda xk: counted.append(1))
    assert info == 0
    x, it, node = _cg(ab, lk, la, lb, nrow, b, pre, rtol=1e-8, max_iter=1000)
    assert node == -1 and abs(it - len(counted)) <= 1 and it > (1 if name == "vcycle" else 5)
    ref = spla.spsolve(M.tocsc(), b)
    scale = np.abs(ref).max()
    assert np.allclose(x, ref_cg, rtol=0, atol=1e-6 * scale)
    x, it, _ = _cg(ab, lk, la, lb, nrow, b, pre, rtol=1e-13, max_iter=1000)
    assert it > 0 and np.allclose(x, ref, rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("name", ["rows", "vcycle"])
def test_cg_reports_a_matrix_that_is_not_positive_definite(name):
    """A negative pivot on row 2 of column 4: the preconditioner's factor finds it at its node
    before any iteration; a matrix whose rows factor but which is indefinite through its links
    is found by the curvature; too few iterations are reported as such."""
    rng = np.random.default_rng(2)
    nrow, ncol = 6, 8
    ab, lk, la, lb = _structured(nrow, ncol, rng)
    b = rng.normal(size=nrow * ncol)
    pre, _ = _scipy_preconditioner(name, ab, lk, la, lb, nrow)
    assert _cg(ab, lk, la, lb, nrow, b, pre, max_iter=1)[1:] == (cg.NOT_CONVERGED, -1)
    bad = ab.copy()
    bad[4 * nrow + 2, 0] = -1.0
    assert _cg(bad, lk, la, lb, nrow, b, pre)[1:] == (cg.NOT_SPD, 4 * nrow + 2)
    if name == "rows":  # rows positive definite, the whole not: links stronger than the rows
        weak = ab.copy()
        weak[:, 0] = np.abs(ab[:, 1]) + 1e-3
        weak[nrow:, 0] += np.abs(ab[:-nrow, 1])
        strong = -1e3 * np.abs(lk) - 1e4
        assert _cg(weak, strong, la, lb, nrow, b, pre)[1:] == (cg.NOT_SPD, -1)


@pytest.mark.parametrize("nrow, ncol, chain, coarsest", [
    (30, 40, True, 2),      # planar sheet, several levels down to 2 rows
    (40, 25, False, 3),     # random lattice
    (40, 25, False, 12),    # default coarsest band
    (8, 30, False, 12),     # one level: the band solves it exactly
    (50, 20, False, 1),     # down to one row, solved by its tridiagonal
])
def test_mg_cg_solves_random_structured_systems(nrow, ncol, chain, coarsest):
    rng = np.random.default_rng(nrow + ncol)
    ab, lk, la, lb = _structured(nrow, ncol, rng, chain)
    b = rng.normal(size=nrow * ncol)
    x, it, H = _solve(ab, lk, la, lb, nrow, b, coarsest_rows=coarsest)
    assert H.nrows[-1] <= max(coarsest, 1) or H.la[H.loff[-2]:].size == 0
    assert 0 < it < (3 if len(H.nrows) == 1 else 60)
    ref = np.linalg.solve(_csr(ab, lk, la, lb, nrow).toarray(), b)
    assert np.allclose(x, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_mg_cg_beats_row_blocks_on_a_laterally_stiff_sheet():
    """Lateral links as stiff as the rows: the V-cycle's iterations stay few where the row
    blocks need about as many as the sheet has rows."""
    rng = np.random.default_rng(3)
    nrow, ncol = 60, 60
    ab, lk, la, lb = _structured(nrow, ncol, rng, chain=True, lateral=(1e3, 1e4), density=1.0)
    b = rng.normal(size=nrow * ncol)
    x_mg, it_mg, _ = _solve(ab, lk, la, lb, nrow, b, rtol=1e-6)
    x, it_pcg, _ = _cg(ab, lk, la, lb, nrow, b, sparse.row_blocks(b.size), 1e-6, 5000)
    assert it_mg < 20 < 2 * it_mg < it_pcg
    assert np.allclose(x_mg, x, rtol=0, atol=1e-4 * np.abs(x).max())


def test_coarse_levels_are_the_galerkin_products():
    rng = np.random.default_rng(5)
    nrow, ncol = 30, 12
    ab, lk, la, lb = _structured(nrow, ncol, rng)
    H = multigrid.build(nrow, ncol, la, lb, coarsest_rows=2)
    assert multigrid.setup(ab, lk, H) == -1
    assert len(H.nrows) >= 3
    M = _csr(ab, lk, la, lb, nrow).toarray()
    for lev in range(len(H.nrows) - 1):
        nr, nc = H.nrows[lev], H.nrows[lev + 1]
        rmap = H.rmap[H.roff[lev]:H.roff[lev + 1]]
        assert set(rmap) == set(range(nc))
        P = np.zeros((nr * ncol, nc * ncol))
        for j in range(ncol):
            P[j * nr + np.arange(nr), j * nc + rmap] = 1.0
        M = P.T @ M @ P
        s, e, ls, le = H.noff[lev + 1], H.noff[lev + 2], H.loff[lev + 1], H.loff[lev + 2]
        Mc = _csr(H.ab[s:e], H.lk[ls:le], H.la[ls:le], H.lb[ls:le], nc).toarray()
        assert np.allclose(Mc, M, rtol=1e-12, atol=1e-9)


def test_vcycle_is_a_symmetric_positive_definite_preconditioner():
    rng = np.random.default_rng(7)
    nrow, ncol = 20, 10
    ab, lk, la, lb = _structured(nrow, ncol, rng, lateral=(1e2, 1e4))
    H = multigrid.build(nrow, ncol, la, lb, coarsest_rows=3)
    multigrid.setup(ab, lk, H)
    n = nrow * ncol
    B = np.zeros((n, n))
    z = np.zeros(n)
    for i in range(n):
        e = np.zeros(n)
        e[i] = 1.0
        multigrid.vcycle(H, e, z)
        B[:, i] = z
    assert np.allclose(B, B.T, rtol=1e-10, atol=1e-12 * np.abs(B).max())
    assert np.linalg.eigvalsh((B + B.T) / 2).min() > 0


def test_mg_cg_reports_an_indefinite_matrix():
    rng = np.random.default_rng(1)
    ab, lk, la, lb = _structured(15, 10, rng)
    ab[37, 0] = -1.0
    H = multigrid.build(15, 10, la, lb, coarsest_rows=3)
    assert _cg(ab, lk, la, lb, 15, rng.normal(size=150), H, 1e-10, 100)[1:] == (cg.NOT_SPD, 37)


def _mesh_matrix(params, p_act):
    lat = lattice_of(params)
    mask = fiber.Desmin().mask_for(lat.pair_distance, params.n_sarcomeres, 200.0,
                                   np.random.default_rng(0))
    mesh, init = build(params, mask, 2.6, np.random.default_rng(1), lat)
    n = mesh.nrow * (params.n_sarcomeres + 1)
    x = init.x.T.ravel().copy()
    x_hist = x - 1e-4 * np.random.default_rng(2).normal(size=n)
    lce = np.tile(init.sl, lat.n_myofibrils) - 0.01
    ab, lk, res = np.zeros((n, 2)), np.zeros(mesh.links.a.size), np.zeros(n)
    assemble_implicit(x, x_hist, init.grips, init.grips, lce.copy(), lce, 0.01, p_act,
                      np.ones(lce.size), mesh, res, ab, lk, True, np.zeros(lce.size))
    return mesh, ab, lk, res


@pytest.mark.parametrize("p_act", [0.0, 50.0])
def test_mg_cg_solves_a_real_mesh_matrix(p_act):
    mesh, ab, lk, res = _mesh_matrix(HEX19, p_act)
    M = _csr(ab, lk, mesh.links.a, mesh.links.b, mesh.nrow)
    ref = spla.spsolve(M.tocsc(), res)
    H = multigrid.build(mesh.nrow, HEX19.n_sarcomeres + 1, mesh.links.a, mesh.links.b,
                        mesh.links.k, coarsest_rows=4)
    assert len(H.nrows) >= 2
    x, it, _ = _cg(ab, lk, mesh.links.a, mesh.links.b, mesh.nrow, res, H, 1e-12, 200)
    assert 0 < it < 40
    assert np.allclose(x, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_mg_is_a_linear_solver_name():
    assert choose("mg", 100) == "mg"
    assert choose("pcg", 100) == "pcg"
    assert choose("auto", 10) == "banded"
    assert choose("auto", 100) == "mg"


@pytest.mark.parametrize("desmin", ["wt", "0.3"])
def test_mg_run_agrees_with_the_banded_solve(desmin):
    short = fiber.FixedEnd(activation_duration_s=0.3)
    runs = [fiber.simulate(short, HEX19, fiber.Desmin.parse(desmin), seed=2, linear_solver=s)
            for s in ("banded", "mg")]
    a, b = (r.summary for r in runs)
    assert a["fixed_end_stress_kPa"] == pytest.approx(b["fixed_end_stress_kPa"], rel=1e-9)
    assert a["final_mean_stagger_um"] == pytest.approx(b["final_mean_stagger_um"], rel=1e-6)
    assert np.allclose(runs[0].sarcomeres.sl_final_um, runs[1].sarcomeres.sl_final_um, atol=1e-8)
