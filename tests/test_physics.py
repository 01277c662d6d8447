"""Invariants of the noninertial mesh and the paper's qualitative findings on small meshes."""

import math

import numpy as np
import pytest
from invariants import assert_force_balance

import fiber
from fiber.mesh import build
from fiber.numerics.solvers import make_integrator
from fiber.run import observables as obs
from fiber.run.contractions import ContractionLog


def _start(params, desmin=1.0, seed=0, mean_sl=2.2):
    mask = fiber.Desmin(fraction=desmin).mask(params.n_myofibrils, params.n_sarcomeres, 200.0,
                                              np.random.default_rng(seed))
    mesh, init = build(params, mask, mean_sl, np.random.default_rng(seed))
    return mesh, init.x.T.ravel().copy(), np.tile(init.sl, params.n_myofibrils), init.grips


@pytest.mark.parametrize("integrator", ["default", "paper"])
def test_rest_stays_at_rest(small_params, integrator):
    mesh, x, lce, grips = _start(small_params)
    solver = make_integrator(integrator, mesh)
    solver.start_phase(0.0, x, lce, grips, (0.0, 0.0), None)
    solver.advance_to(0.05)
    assert np.abs(solver.x - x).max() < 1e-9


@pytest.mark.parametrize("active", [False, True])
def test_force_balance_through_every_cross_section(small_params, active):
    """Summing the nodal equations left of any cut: row tensions add up to the grip force."""
    mesh, x, lce, grips = _start(small_params, desmin=0.5)
    solver = make_integrator("default", mesh, atol_um=1e-6, newton_tol_um=1e-11)
    solver.start_phase(0.0, x, lce, grips, (-42.5, 42.5), 0.0 if active else None)
    solver.advance_to(0.1)
    assert_force_balance(solver)


def test_mirror_symmetry_without_noise(short_fixed_end):
    params = fiber.Params(n_myofibrils=4, n_sarcomeres=20, lambda_variation=0.0)
    r = fiber.simulate(short_fixed_end, params, fiber.Desmin(), seed=0)
    sl = r.sarcomeres.pivot(index="myofibril", columns="sarcomere", values="sl_final_um").to_numpy()
    assert np.allclose(sl, sl[:, ::-1], atol=1e-7)   # about the fiber centre
    assert np.allclose(sl, sl[::-1, :], atol=1e-7)   # about the fiber axis
    assert not np.allclose(sl[:, 0], sl[:, 10], atol=1e-3)  # but not trivially uniform


def test_same_seed_same_bits(small_params, short_fixed_end):
    a = fiber.simulate(short_fixed_end, small_params, fiber.Desmin(fraction=0.25, placement="ecm"), seed=7)
    b = fiber.simulate(short_fixed_end, small_params, fiber.Desmin(fraction=0.25, placement="ecm"), seed=7)
    c = fiber.simulate(short_fixed_end, small_params, fiber.Desmin(fraction=0.25, placement="ecm"), seed=8)
    for name in ("time_series", "stagger", "sl_trace", "sarcomeres"):
        assert getattr(a, name).equals(getattr(b, name))
    assert not a.sarcomeres.equals(c.sarcomeres)


def test_seed_fixes_the_fiber_across_desmin_conditions(small_params, short_fixed_end):
    wt = fiber.simulate(short_fixed_end, small_params, fiber.Desmin(fraction=1.0), seed=3)
    null = fiber.simulate(short_fixed_end, small_params, fiber.Desmin(fraction=0.0), seed=3)
    assert np.array_equal(wt.sarcomeres.lambda_um, null.sarcomeres.lambda_um)


def test_passive_null_stagger_exceeds_wild_type():
    params = fiber.Params(n_myofibrils=6, n_sarcomeres=40)
    stretch = fiber.PassiveStretch()
    for seed in range(2):
        wt = fiber.simulate(stretch, params, fiber.Desmin(fraction=1.0), seed=seed)
        null = fiber.simulate(stretch, params, fiber.Desmin(fraction=0.0), seed=seed)
        late_wt = wt.time_series.query("mean_sl_um > 3.2").mean_stagger_um.to_numpy()
        late_null = null.time_series.query("mean_sl_um > 3.2").mean_stagger_um.to_numpy()
        assert np.all(late_null > late_wt)
        assert np.all(np.diff(late_null) > 0)  # rises with strain
    # tendons pin the fiber ends
    end = null.stagger[null.stagger.t_s == null.stagger.t_s.max()]
    assert end.stagger_um.iloc[0] < 1e-3 * end.stagger_um.max()


def test_fixed_end_end_sarcomeres_shorten_centre_lengthens(small_params):
    r = fiber.simulate(fiber.FixedEnd(), small_params, fiber.Desmin(), seed=0)
    trace = r.sl_trace.pivot(index="t_activation_s", columns="sarcomere", values="sl_um")
    start, end = trace.iloc[0], trace.iloc[-1]
    n = small_params.n_sarcomeres
    assert end[1] < start[1] - 0.3 and end[n] < start[n] - 0.3
    assert end[n // 2] > start[n // 2]


def test_linear_ecm_is_stress_free_at_rest_and_hookean():
    params = fiber.Params(n_myofibrils=3, n_sarcomeres=10, ecm_model="linear")
    mesh, x, lce, grips = _start(params)
    zero_v = np.zeros_like(x)
    t = obs.element_tensions(x, zero_v, lce, mesh)
    assert np.allclose(t[[0, -1]], 0.0)
    stretched = obs.grid(x, mesh).copy()
    stretched[0] *= 1.1  # 10 % longer elements in ECM row 0
    t = obs.element_tensions(stretched.T.ravel(), zero_v, lce, mesh)
    d = params.derived()
    expected = d.k_ecm_linear_nN_per_um * 0.1 * mesh.lin_rest[0]
    assert np.allclose(t[0], expected)
    # 743 kPa at SL_max on the ECM area, as the documented ECM law says
    sl_max = params.ecm_sl_max_um
    assert d.k_ecm_linear_nN_per_um * (sl_max - 2.2) == pytest.approx(743 * 0.1 * 0.6)
    law = fiber.model.constitutive.ecm_stress_curve(np.array([2.2, sl_max]), params)
    assert law == pytest.approx([0.0, 743.0])
    # the Hookean modulus: 743 kPa over the strain (SL_max - 2.2) / 2.2
    assert fiber.model.constitutive.ecm_modulus_MPa(3.0, params) == pytest.approx(0.743 * 2.2 / (sl_max - 2.2))
    assert expected / d.area_ecm_um2 == pytest.approx(
        fiber.model.constitutive.ecm_stress_curve(1.1 * mesh.lin_rest[0], params)
        - fiber.model.constitutive.ecm_stress_curve(mesh.lin_rest[0], params))
    solver = make_integrator("default", mesh)
    solver.start_phase(0.0, x, lce, grips, (0.0, 0.0), None)
    solver.advance_to(0.05)
    assert np.abs(solver.x - x).max() < 1e-9


def test_exponential_ecm_law_passes_through_its_anchor():
    p = fiber.Params(ecm_model="exponential", ecm_sl_max_um=5.0, ecm_lambda_um=0.5)
    s = fiber.model.constitutive.ecm_stress_curve(np.array([5.0, 4.5]), p)
    assert s == pytest.approx([743.0, 743.0 * math.exp(-1.0)])


def test_null_deficit_is_load_sharing_with_the_ecm():
    """Finding 1 on the paper's mesh: desmin tethers the end Z-disks to the ECM.

    The myofibril-only force (the paper's stress) drops by 10-30 % without desmin while the
    total grip force stays within 2 %, and the null end sarcomeres end shorter
    (docs/explanation/evidence/calibration.md).
    """
    runs = {d: fiber.simulate(fiber.FixedEnd(), fiber.Params(), fiber.Desmin(fraction=f), seed=1)
            for d, f in (("wt", 1.0), ("null", 0.0))}
    s = {d: r.summary for d, r in runs.items()}
    deficit = 1 - s["null"]["fixed_end_stress_myofibril_kPa"] / s["wt"]["fixed_end_stress_myofibril_kPa"]
    total = 1 - s["null"]["fixed_end_stress_total_kPa"] / s["wt"]["fixed_end_stress_total_kPa"]
    assert 0.10 < deficit < 0.30
    assert abs(total) < 0.02
    end_sl = {d: r.sarcomeres.query("sarcomere in (1, 200)").sl_final_um.mean() for d, r in runs.items()}
    assert end_sl["null"] < end_sl["wt"] - 0.05


@pytest.mark.parametrize("geometry", ["planar", "hexagonal"])
def test_probe_reads_what_the_observables_read_bit_for_bit(geometry):
    # the recorder reads a run through obs.Probe (its row indices worked out once): the same
    # numbers, to the bit, as the functions a user calls, on a perturbed state
    params = fiber.Params(geometry=geometry, n_myofibrils=7 if geometry == "hexagonal" else 4,
                          n_sarcomeres=12)
    lattice = fiber.mesh.lattice_of(params)
    mesh, init, _ = fiber.mesh.build_fiber(params, fiber.Desmin(), 3, 2.4, lattice)
    x = init.state(params.n_myofibrils)[0] + np.random.default_rng(1).normal(0.0, 0.05, mesh.nrow * 13)
    probe = obs.Probe(mesh, lattice.neighbours)
    assert probe.mean_sl(x) == obs.mean_sl(x, mesh)
    assert np.array_equal(probe.stagger_per_zdisk(x), obs.stagger_per_zdisk(x, mesh, lattice.neighbours))
    for myofibril in range(1, params.n_myofibrils + 1):
        assert np.array_equal(probe.sarcomere_lengths_of(x, myofibril),
                              obs.sarcomere_lengths(x, mesh)[myofibril - 1])


# ------------------------------------------------------------------ observables by hand
def _aligned(geometry, n_myofibrils, sl_um=2.5):
    """A 4-sarcomere wild-type mesh, its lattice and its Z-disk grid (rows, 5) with every row's
    Z-disk j at j x ``sl_um`` [um]: no stagger, no link force."""
    params = fiber.Params(geometry=geometry, n_myofibrils=n_myofibrils, n_sarcomeres=4)
    lattice = fiber.mesh.lattice_of(params)
    mesh, _, _ = fiber.mesh.build_fiber(params, fiber.Desmin(), 0, 2.2, lattice)
    return params, mesh, lattice, np.tile(np.arange(5) * sl_um, (mesh.nrow, 1))


def _flat(g):
    return g.T.ravel()  # the state vector: Z-disk column by column, every row in each


def _row_of(mesh, myofibril):
    return int(np.flatnonzero(mesh.ce_row == myofibril - 1)[0])


def test_sarcomere_lengths_and_mean_sl_by_hand():
    _, mesh, lattice, g = _aligned("planar", 3)
    g[_row_of(mesh, 1)] = np.cumsum([0.0, 2.0, 2.5, 3.0, 2.6])
    g[_row_of(mesh, 3)] = 1.0 + np.cumsum([0.0, 2.4, 2.4, 2.4, 3.2])  # offset: lengths only
    g[0] = np.cumsum([0.0, 9.0, 1.0, 1.0, 1.0])  # an ECM row: no sarcomeres
    x = _flat(g)
    expected = [[2.0, 2.5, 3.0, 2.6], [2.5] * 4, [2.4, 2.4, 2.4, 3.2]]
    np.testing.assert_allclose(obs.sarcomere_lengths(x, mesh), expected, atol=1e-12)
    probe = obs.Probe(mesh, lattice.neighbours)
    for myofibril in (1, 2, 3):
        np.testing.assert_allclose(probe.sarcomere_lengths_of(x, myofibril), expected[myofibril - 1],
                                   atol=1e-12)
    assert obs.mean_sl(x, mesh) == pytest.approx(30.5 / 12) == probe.mean_sl(x)


def test_stagger_by_hand_on_a_planar_sheet():
    """|x_b - x_a| over laterally adjacent myofibril Z-disks, averaged per Z-disk column
    (Simulations); the ECM rows carry no Z-disks (M-14)."""
    _, mesh, lattice, g = _aligned("planar", 3)
    assert np.array_equal(obs.stagger_per_zdisk(_flat(g), mesh, lattice.neighbours), np.zeros(5))
    g[_row_of(mesh, 2), 2] += 0.3   # the middle myofibril: both of its pairs
    g[_row_of(mesh, 1), 3] -= 0.1   # an outer one: one pair of two
    g[0, 1] += 5.0                  # an ECM row: none
    x = _flat(g)
    expected = [0.0, 0.0, 0.3, 0.05, 0.0]
    np.testing.assert_allclose(obs.stagger_per_zdisk(x, mesh, lattice.neighbours), expected, atol=1e-12)
    np.testing.assert_allclose(obs.Probe(mesh, lattice.neighbours).stagger_per_zdisk(x), expected,
                               atol=1e-12)


def test_stagger_by_hand_on_a_hexagonal_bundle():
    """Seven myofibrils, a centre and a ring of six: 12 adjacent pairs, 6 of them the centre's
    and 3 each ring myofibril's; a Z-disk moved by d staggers its column by d x pairs / 12."""
    _, mesh, lattice, g = _aligned("hexagonal", 7)
    myo = obs.myofibril_rows(mesh)
    r = np.hypot(lattice.y_um, lattice.z_um)[myo]
    centre, ring = int(myo[np.argmin(r)]), int(myo[np.argmax(r)])
    assert len(lattice.neighbours) == 12
    g[centre, 1] += 0.4
    g[ring, 3] += 0.4
    g[np.flatnonzero(mesh.ce_row < 0), 2] += 3.0  # every ECM row: none of it counts
    x = _flat(g)
    expected = [0.0, 0.4 * 6 / 12, 0.0, 0.4 * 3 / 12, 0.0]
    np.testing.assert_allclose(obs.stagger_per_zdisk(x, mesh, lattice.neighbours), expected, atol=1e-12)
    np.testing.assert_allclose(obs.Probe(mesh, lattice.neighbours).stagger_per_zdisk(x), expected,
                               atol=1e-12)


def test_link_forces_by_hand_from_eq1():
    """One Z-disk of the myofibril beside an ECM row moved 0.05 um along the fiber: the two
    desmin links at it, one to the ECM and one to the next myofibril, carry k f(0.05) (Eq 1,
    L the myofibril spacing, k = E A / L of Table 1's filament), positive where the moved
    end is b; every other link nothing. The eccentric log sums them the same way."""
    params, mesh, _, g = _aligned("planar", 3)
    row = _row_of(mesh, 1)
    assert g.shape[0] == 5 and row == 1  # ECM row 0 beside it
    g[row, 2] += 0.05
    x = _flat(g)
    L = params.myofibril_spacing_nm * 1e-3  # 0.019 um
    k = params.desmin_modulus_MPa * 1e3 * math.pi * (params.desmin_filament_diameter_nm * 1e-3 / 2) ** 2 / L
    f = 0.05 * (1.0 - L / math.sqrt(L ** 2 + 0.05 ** 2))  # Eq 1: 0.0322 um of the 0.05
    assert f == pytest.approx(0.03224, abs=1e-5)
    force = obs.link_forces(x, mesh)
    links = mesh.links
    touch = ((links.a == 2 * mesh.nrow + row) | (links.b == 2 * mesh.nrow + row))
    assert touch.sum() == 2 and (force[~touch] == 0).all()
    sign = np.where(links.b[touch] == 2 * mesh.nrow + row, 1.0, -1.0)
    np.testing.assert_allclose(force[touch], sign * k * f, rtol=1e-12)
    to_ecm = obs.ecm_links(mesh)
    assert to_ecm.sum() == 2 * 3 and (to_ecm & touch).sum() == 1  # 2 interfaces x N - 1 links
    log = ContractionLog(fiber.Eccentric(), mesh, params)
    seen = log.observe(x)
    assert seen["desmin_force_nN"] == pytest.approx(2 * k * f, rel=1e-12)
    assert seen["ecm_link_force_nN"] == pytest.approx(k * f, rel=1e-12)
    assert seen["ecm_link_force_max_nN"] == pytest.approx(k * f, rel=1e-12)
    # moved back by the same amount: the same forces, opposite in sign
    g[row, 2] -= 0.1
    np.testing.assert_allclose(obs.link_forces(_flat(g), mesh), -force, rtol=1e-12)
