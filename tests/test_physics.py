"""Invariants of the noninertial mesh and the paper's qualitative findings on small meshes."""

import math

import numpy as np
import pytest
from invariants import assert_force_balance

import fiber
from fiber.mesh import build
from fiber.numerics.solvers import make_integrator
from fiber.run import observables as obs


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
