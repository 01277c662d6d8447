"""The hexagonal bundle (M-19) and the PCG linear solver (N-7).

Covers the lattice's structure, the generalised desmin placement, the planar sheet unchanged
by the generalisation, force balance and symmetry of a 3D fiber, and the solvers agreeing.
"""

import json

import numpy as np
import pytest
from invariants import assert_force_balance

import fiber
from fiber.cli import main
from fiber.mesh import build, hexagonal_lattice, lattice_of, planar_lattice
from fiber.mesh.lattice import v_order
from fiber.model.desmin import planar_pair_distance
from fiber.numerics.linalg import cg, sparse
from fiber.numerics.solvers import make_integrator

HEX7 = fiber.Params(geometry="hexagonal", n_myofibrils=7, n_sarcomeres=20)
HEX19 = fiber.Params(geometry="hexagonal", n_myofibrils=19, n_sarcomeres=30)
SHORT = fiber.FixedEnd(activation_duration_s=0.3)


# ---------------------------------------------------------------- lattice
@pytest.mark.parametrize("R, perimeter, myo_pairs, ecm_links", [
    (7, 6, 12, 18),      # 6 corners, 3 sarcolemma sites each
    (19, 12, 42, 30),    # 6 corners x 3 + 6 edge myofibrils x 2
    (61, 24, 156, 54),   # 6 x 3 + 18 x 2
])
def test_full_hexagons_have_the_lattice_counts(R, perimeter, myo_pairs, ecm_links):
    lat = hexagonal_lattice(R, 0.619, 0.1)
    assert lat.n_myofibrils == R and lat.ecm_rows.size == perimeter
    assert lat.nrow == R + perimeter and len(lat.neighbours) == myo_pairs
    assert lat.n_pairs == myo_pairs + ecm_links
    # every myofibril has 6 neighbours counting the sarcolemma sites
    rows = np.concatenate([lat.pairs.ravel()])
    assert np.all(np.bincount(rows, minlength=lat.nrow)[:R] == 6)
    # neighbours sit one pitch apart; the first myofibril is on the axis
    d = np.hypot(*(np.stack([lat.y_um, lat.z_um])[:, lat.neighbours[:, 0]]
                   - np.stack([lat.y_um, lat.z_um])[:, lat.neighbours[:, 1]]))
    assert np.allclose(d, 0.619)
    assert lat.y_um[0] == 0 and lat.z_um[0] == 0 and lat.central_myofibril == 1


def test_ecm_ring_area_is_perimeter_times_thickness():
    R, pitch, t = 61, 0.619, 0.1
    lat = hexagonal_lattice(R, pitch, t)
    circle = 2 * np.sqrt(np.pi * R * np.sqrt(3) / 2 * pitch ** 2)
    assert lat.ecm_area_um2.sum() == pytest.approx(circle * t)
    corners = np.bincount(lat.pairs[lat.pair_distance == 0.5][:, 1] - R) == 3
    area = lat.ecm_area_um2
    assert np.allclose(area[corners] / area[~corners].mean(), 1.5)  # 3 sites vs 2


def test_pairs_are_in_a_v_of_distance_from_the_ecm():
    lat = hexagonal_lattice(61, 0.619, 0.1)
    d = lat.pair_distance
    mid = d.size // 2
    assert d[0] == d[-1] == 0.5 and d[mid] == d.max()
    assert np.all(np.diff(d[:mid + 1]) >= 0) and np.all(np.diff(d[mid:]) <= 0)


@pytest.mark.parametrize("R", [2, 3, 10, 11])
def test_planar_lattice_is_the_papers_interfaces(R):
    lat = planar_lattice(R, 0.619, 0.06)
    assert np.array_equal(lat.pairs, np.stack([np.arange(R + 1), np.arange(1, R + 2)], axis=1))
    assert np.array_equal(lat.pair_distance, planar_pair_distance(R))
    assert np.array_equal(v_order(lat.pair_distance), np.arange(R + 1))  # already a V
    assert lat.central_myofibril == (R + 1) // 2 or R % 2 == 0


# ---------------------------------------------------------------- placement
def test_planar_mask_is_the_lattice_mask():
    R, N = 10, 50
    for placement in ("random", "ecm", "central", "nearest_ecm"):
        d = fiber.Desmin(fraction=0.3, placement=placement)
        a = d.mask(R, N, 200.0, np.random.default_rng(4))
        b = d.mask_for(planar_lattice(R, 0.6, 0.06).pair_distance, N, 200.0, np.random.default_rng(4))
        assert np.array_equal(a, b)


def test_hexagonal_placement_ranks_links_by_distance_from_the_ecm():
    lat = hexagonal_lattice(61, 0.619, 0.1)
    N = 200

    def mean_distance(placement):
        m = fiber.Desmin(fraction=0.05, placement=placement).mask_for(
            lat.pair_distance, N, 200.0, np.random.default_rng(0))
        return lat.pair_distance[np.nonzero(m)[0]].mean()

    ecm, rnd, central = (mean_distance(p) for p in ("ecm", "random", "central"))
    assert ecm < rnd < central
    assert ecm < 0.8 and central > lat.pair_distance.max() - 1.0
    exact = fiber.Desmin(fraction=lat.ecm_pair_fraction, placement="nearest_ecm").mask_for(
        lat.pair_distance, N, 200.0, np.random.default_rng(0))
    assert np.array_equal(exact.any(axis=1), lat.pair_distance == 0.5) and exact[lat.pair_distance == 0.5].all()


# ---------------------------------------------------------------- planar unchanged
@pytest.mark.parametrize("desmin, placement, stress, stagger", [
    # values of the planar model since the CE solve stops at an update of 1e-10 um instead of
    # 1e-12 (N-2): its tangent moves by ~1e-7 and with it Newton's path, so the
    # results move within Newton's tolerance, by at most 2.1e-11 (stress) and 2.0e-10 (stagger);
    # before (wt, null, 0.1 ecm, 0.1 central, 0.2 nearest_ecm): 262.70387400543063,
    # 249.29213715302433, 251.49005943537537, 250.96142645608043, 257.21767390406814 kPa,
    # staggers 0.045410077982501545, 0.14984666853802053, 0.11145717114969485,
    # 0.1247072505895249, 0.23791568202812508; before, since the banded factor keeps its pivots'
    # reciprocals (N-7; 0.1 central: 250.96142645662812, -2.2e-12) and, before it, the CE solve
    # evaluates the force-velocity law in the reduced velocity (N-2; 0.1 central:
    # 250.96142645582873, +3.2e-12; the others within 1e-12 both times); before, since
    # the banded factor got its fixed-bandwidth copy and the
    # phase loop moved to fiber.numerics.stepping (bandwidth 8 here takes the general loop; the paper's
    # 12 is bit-identical), a round-off change of at most 1.7e-12 (0.1 central: 250.9614264562506, stagger 0.12470725058956315);
    # before, since the CE lengths follow Newton's last update linearly (N-3),
    # which moved them by at most 4e-6 (stress) and 1.3e-5 (stagger) (the error estimate's
    # divided differences by weights, by 2e-11); before, since Newton's early stop:
    # 262.70448509753834, 249.29209998097525, 251.49100056719982, 250.96141849884833,
    # 257.21789134945567 kPa; before the cross-section became a lattice (commit 541f1bf) within
    # 3e-6 of those
    ("wt", "random", 262.703874010923, 0.04541007797335675),
    ("null", "random", 249.29213715567437, 0.14984666851517314),
    ("0.1", "ecm", 251.49005943534578, 0.11145717114910571),
    ("0.1", "central", 250.96142645618406, 0.12470725058368326),
    ("0.2", "nearest_ecm", 257.217673905075, 0.23791568200965785),
])
def test_planar_results_are_unchanged(desmin, placement, stress, stagger):
    r = fiber.simulate(fiber.FixedEnd(), fiber.Params(n_myofibrils=6, n_sarcomeres=40),
                       fiber.Desmin.parse(desmin, placement), seed=3)
    assert r.summary["fixed_end_stress_kPa"] == pytest.approx(stress, rel=1e-12)
    assert r.summary["final_mean_stagger_um"] == pytest.approx(stagger, rel=1e-10)


# ---------------------------------------------------------------- 3D mechanics
def _start(params, fraction, seed=0, mean_sl=2.4):
    lat = lattice_of(params)
    mask = fiber.Desmin(fraction=fraction).mask_for(lat.pair_distance, params.n_sarcomeres, 200.0,
                                                    np.random.default_rng(seed))
    mesh, init = build(params, mask, mean_sl, np.random.default_rng(seed), lat)
    return mesh, init.x.T.ravel().copy(), np.tile(init.sl, params.n_myofibrils), init.grips


@pytest.mark.parametrize("solver", ["banded", "pcg"])
@pytest.mark.parametrize("active", [False, True])
def test_hexagonal_force_balance_through_every_cross_section(solver, active):
    mesh, x, lce, grips = _start(HEX7, 0.5)
    s = make_integrator("default", mesh, atol_um=1e-6, newton_tol_um=1e-11, linear_solver=solver,
                        pcg_rtol=1e-13)
    s.start_phase(0.0, x, lce, grips, (-42.5, 42.5), 0.0 if active else None)
    s.advance_to(0.1)
    assert_force_balance(s)


@pytest.mark.parametrize("solver", ["banded", "pcg"])
def test_hexagonal_rest_stays_at_rest(solver):
    mesh, x, lce, grips = _start(HEX7, 1.0)
    s = make_integrator("default", mesh, linear_solver=solver)
    s.start_phase(0.0, x, lce, grips, (0.0, 0.0), None)
    s.advance_to(0.05)
    assert np.abs(s.x - x).max() < 1e-9


def test_symmetric_bundle_gives_equivalent_myofibrils_equal_lengths():
    """Without lambda noise and with every link, the 6 outer myofibrils of a 7-bundle are
    images of each other under the lattice's rotations, and the fiber is mirror-symmetric."""
    r = fiber.simulate(SHORT, HEX7.replace(lambda_variation=0.0), fiber.Desmin(), seed=0)
    sl = r.sarcomeres.pivot(index="myofibril", columns="sarcomere", values="sl_final_um").to_numpy()
    assert np.allclose(sl[1:], sl[1], atol=1e-7)
    assert np.allclose(sl, sl[:, ::-1], atol=1e-7)
    assert not np.allclose(sl[0], sl[1], atol=1e-4)  # the axis myofibril differs from the ring


def test_hexagonal_run_records_per_myofibril_table():
    r = fiber.simulate(SHORT, HEX19, fiber.Desmin(), seed=1)
    m = r.myofibrils
    assert len(m) == 19 and list(m.myofibril) == list(range(1, 20))
    assert m.ecm_distance.max() == 3 and m.ecm_distance.min() == 1
    assert r.summary["geometry"] == "hexagonal" and r.summary["n_links"] == 72 * 29
    ends = r.sarcomeres[r.sarcomeres.sarcomere.isin([1, 30])].groupby("myofibril").sl_final_um.mean()
    assert np.allclose(m.set_index("myofibril").end_sl_final_um, ends)


@pytest.mark.parametrize("desmin", ["wt", "0.3"])
def test_solvers_agree_on_a_hexagonal_fiber(desmin):
    runs = [fiber.simulate(SHORT, HEX19, fiber.Desmin.parse(desmin), seed=2, linear_solver=s)
            for s in ("banded", "pcg")]
    a, b = (r.summary for r in runs)
    assert a["fixed_end_stress_kPa"] == pytest.approx(b["fixed_end_stress_kPa"], rel=1e-9)
    assert a["final_mean_stagger_um"] == pytest.approx(b["final_mean_stagger_um"], rel=1e-6)
    assert np.allclose(runs[0].sarcomeres.sl_final_um, runs[1].sarcomeres.sl_final_um, atol=1e-8)


def test_null_bundle_loses_stress_and_staggers_more():
    """C3 in miniature: the 3D bundle keeps the paper's direction (null: less stress, more stagger)."""
    wt, null = (fiber.simulate(SHORT, HEX19, fiber.Desmin.parse(d), seed=2).summary for d in ("wt", "null"))
    assert null["fixed_end_stress_kPa"] < wt["fixed_end_stress_kPa"]
    assert null["final_mean_stagger_um"] > 3 * wt["final_mean_stagger_um"]


# ---------------------------------------------------------------- PCG
def _random_structured(nrow, ncol, rng):
    n = nrow * ncol
    ab, lk = np.zeros((n, 2)), []
    la, lb = [], []
    for i in range(n - nrow):
        sparse.add_longitudinal(ab, i, nrow, rng.uniform(1e3, 1e4))
    ab[:, 0] += rng.uniform(1, 10, n)
    for j in range(ncol):
        for r in range(nrow - 1):
            la.append(j * nrow + r)
            lb.append(j * nrow + r + 1 + (r % 2) * min(1, nrow - r - 2))
    la, lb = np.array(la), np.array(lb)
    lk = np.zeros(la.size)
    for i, (a, b) in enumerate(zip(la, lb)):
        sparse.add_link(ab, lk, i, a, b, rng.uniform(0, 200))
    dense = np.diag(ab[:, 0]) + np.diag(ab[:-nrow, 1], nrow) + np.diag(ab[:-nrow, 1], -nrow)
    for a, b, v in zip(la, lb, lk):
        dense[a, b] += v
        dense[b, a] += v
    return ab, lk, la, lb, dense


def test_pcg_solves_the_structured_system():
    rng = np.random.default_rng(0)
    nrow, ncol = 5, 30
    ab, lk, la, lb, dense = _random_structured(nrow, ncol, rng)
    b = rng.normal(size=nrow * ncol)
    x = b.copy()
    it, _ = cg.cg(ab, lk, la, lb, nrow, x, np.zeros((4, b.size)), 1e-12, 500,
                  sparse.row_blocks(b.size))
    assert 0 < it < 100
    assert np.allclose(x, np.linalg.solve(dense, b), rtol=1e-9, atol=1e-12)
    y = np.zeros_like(b)
    sparse.matvec(ab, lk, la, lb, nrow, x, y)
    assert np.allclose(y, b)


def test_pcg_reports_an_indefinite_matrix():
    rng = np.random.default_rng(1)
    ab, lk, la, lb, _ = _random_structured(3, 10, rng)
    ab[7, 0] = -1.0
    assert cg.cg(ab, lk, la, lb, 3, rng.normal(size=30), np.zeros((4, 30)), 1e-10, 100,
                 sparse.row_blocks(30)) == (cg.NOT_SPD, 7)


def test_cli_runs_a_hexagonal_fiber(tmp_path, capsys):
    out = tmp_path / "hex.parquet"
    assert main(["run", "fixed-end", "--geometry", "hexagonal", "--myofibrils", "7",
                 "--sarcomeres", "20", "--protocol-param", "activation_duration_s=0.2",
                 "--out", str(out), "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["geometry"] == "hexagonal" and summary["n_myofibrils"] == 7
    assert len(fiber.read_result(out).myofibrils) == 7
