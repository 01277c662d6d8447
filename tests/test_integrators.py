"""The default integrator against the paper's scheme; convergence in the time step."""

import numpy as np
import pytest

import fiber
from fiber.numerics.solvers import make_integrator

TINY = fiber.Params(n_myofibrils=3, n_sarcomeres=10)
QUICK = fiber.FixedEnd(sl_activation_um=2.8, activation_duration_s=0.3)


@pytest.mark.parametrize("desmin", [1.0, 0.0])
def test_default_agrees_with_paper_scheme(small_params, desmin):
    """Issue criterion on a 4 x 20 fiber: fixed-end stress within 0.5 %, final stagger within 2 %."""
    runs = {name: fiber.simulate(fiber.FixedEnd(), small_params, fiber.Desmin(fraction=desmin),
                                 seed=1, integrator=name).summary for name in ("default", "paper")}
    ref, ours = runs["paper"], runs["default"]
    assert ours["fixed_end_stress_kPa"] == pytest.approx(ref["fixed_end_stress_kPa"], rel=5e-3)
    assert ours["final_mean_stagger_um"] == pytest.approx(ref["final_mean_stagger_um"], rel=2e-2)
    assert ours["n_steps"] * 100 < ref["n_steps"]


def _final_sl(integrator, **options):
    r = fiber.simulate(QUICK, TINY, fiber.Desmin(), seed=2, integrator=integrator, **options)
    return r.sarcomeres.sl_final_um.to_numpy(), r.summary["fixed_end_stress_kPa"]


def test_paper_scheme_converges_first_order():
    # dt = 1e-5 s is within a factor 2 of the explicit SE stability limit (N-1)
    ref, _ = _final_sl("paper", dt_s=1.25e-6)
    errors = [np.abs(_final_sl("paper", dt_s=dt)[0] - ref).max() for dt in (1e-5, 5e-6, 2.5e-6)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 1.6), errors


def test_default_converges_to_the_paper_limit():
    ref, ref_stress = _final_sl("paper", dt_s=2.5e-6)
    errors = []
    for atol in (1e-5, 1e-6, 1e-7):
        sl, stress = _final_sl("default", atol_um=atol)
        errors.append(np.abs(sl - ref).max())
        assert stress == pytest.approx(ref_stress, rel=5e-3)
    assert errors[0] > errors[1] > errors[2] and errors[-1] < 1e-5, errors


def test_pop_factor_applies_only_while_a_sarcomere_pops():
    """pop_factor scales the tolerances while an active CE lengthens faster than Vmax
    (N-3). Activated at 3.4 um the 3 x 10 fiber pops no sarcomere (its passive stretch moves some
    CEs faster than Vmax, but they are inactive): any factor gives the same run, bit for bit.
    At 3.6 um sarcomeres pop: a tighter tolerance takes more steps, the default 16 fewer."""
    def run(sl_um, factor):
        protocol = fiber.FixedEnd(sl_activation_um=sl_um, activation_duration_s=0.5)
        r = fiber.simulate(protocol, TINY, fiber.Desmin(), seed=2, pop_factor=factor)
        return r.summary, r.sarcomeres.sl_final_um.to_numpy()

    calm, calm_sl = run(3.4, 1.0)
    assert calm_sl.max() < 3.9  # nothing popped
    for factor in (0.25, 16.0):
        other, other_sl = run(3.4, factor)
        assert other["n_steps"] == calm["n_steps"] and np.array_equal(other_sl, calm_sl)
        assert other["fixed_end_stress_kPa"] == calm["fixed_end_stress_kPa"]
    (pops, pops_sl), (tight, _), (loose, loose_sl) = run(3.6, 1.0), run(3.6, 0.25), run(3.6, 16.0)
    assert (pops_sl > 3.9).sum() >= 3 and (loose_sl > 3.9).sum() >= 3
    assert tight["n_steps"] > 1.2 * pops["n_steps"] > 1.2 ** 2 * loose["n_steps"]
    assert loose["fixed_end_stress_kPa"] == pytest.approx(pops["fixed_end_stress_kPa"], rel=0.02)
    for bad in (0.0, -1.0, float("inf"), float("nan")):
        with pytest.raises(fiber.ParameterError, match="pop_factor"):
            run(3.6, bad)


def test_paper_scheme_refuses_unstable_steps():
    with pytest.raises(fiber.ParameterError, match="dt_s"):
        fiber.simulate(QUICK, TINY, fiber.Desmin(), seed=0, integrator="paper", dt_s=2e-3)
    with pytest.raises(fiber.ParameterError, match="stability limit"):
        fiber.simulate(QUICK, TINY.replace(passive_viscosity_kPa_s=0.005), fiber.Desmin(), seed=0,
                       integrator="paper")


@pytest.mark.parametrize("bad", ["nan", "length"])
def test_blow_up_names_time_row_and_column(bad):
    from fiber.mesh import build
    mesh, init = build(TINY, np.ones((4, 9), bool), 2.2, np.random.default_rng(0))
    x = init.x.T.ravel().copy()
    node = 5 * mesh.nrow + 2  # row 2, column 5
    x[node] = np.nan if bad == "nan" else x[node - mesh.nrow] + 0.01
    with pytest.raises(fiber.SimulationError, match=r"t = 0.25 s, row 2, column 5"):
        make_integrator("default", mesh).check(x, 0.25)


# --- non-finite states and blow-ups (N-4) -------------------------------------

def _tiny_state(params=TINY, mean_sl_um=2.6):
    from fiber.mesh import build
    mesh, init = build(params, np.ones((params.n_myofibrils + 1, params.n_sarcomeres - 1), bool),
                       mean_sl_um, np.random.default_rng(0))
    return mesh, init.x.T.ravel().copy(), np.tile(init.sl, params.n_myofibrils), init.grips


def _newton_once(mesh, x, x_hist, grips, lce_hist, lce, p_act_nN, solver="banded", tol=1e-8,
                 scalars=None):
    """One Newton solve of _newton in place in x and lce; ``scalars`` carries the contraction
    constant between calls (a fresh record knows none)."""
    from fiber.numerics.solvers.implicit import (
        STATS,
        STEP_SCALARS,
        Tolerances,
        Trial,
        _newton,
        newton_system,
    )
    system, preconditioner = newton_system(mesh, solver)
    if solver == "mg":  # the hierarchy all the way down to one row
        from fiber.numerics.linalg import multigrid
        preconditioner = multigrid.build(mesh.nrow, mesh.n_elem + 1, mesh.links.a, mesh.links.b,
                                         coarsest_rows=1)
    tolerances = Tolerances(atol_um=1.0, newton_tol_um=tol, max_newton=12, h_max_s=1.0,
                            pop_factor=1.0, cg_rtol=1e-10, cg_max_iter=500)
    trial = Trial(x, x_hist, lce, lce_hist, np.zeros(lce.size), grips, grips)
    return _newton(trial, 1e-3, p_act_nN, np.ones(lce.size), tol, mesh, system, preconditioner,
                   tolerances,
                   np.zeros(1, STEP_SCALARS) if scalars is None else scalars,
                   np.zeros(1, STATS))


@pytest.mark.parametrize("solver", ["banded", "pcg", "mg"])
def test_newton_does_not_count_a_nan_update_as_converged(solver):
    """One NaN in the history: the residual is NaN while A/h + K stays SPD. The solve spreads
    the NaN to every update and max(0, NaN) = 0 would pass the convergence test."""
    from fiber.numerics.solvers.implicit import BAD_FORCE
    mesh, x, lce, grips = _tiny_state()
    x_hist = x.copy()
    x_hist[5 * mesh.nrow + 2] = np.nan  # row 2, column 5
    it, node, status = _newton_once(mesh, x, x_hist, grips, lce.copy(), lce, 50.0, solver)
    assert it < 0 and status == BAD_FORCE
    assert node % mesh.nrow == 2 and node // mesh.nrow in (4, 5, 6)


def test_newton_refuses_a_nan_contractile_history():
    from fiber.numerics.solvers.implicit import CONVERGED
    mesh, x, lce, grips = _tiny_state()
    lce_hist = lce.copy()
    q = 1 * TINY.n_sarcomeres + 3  # myofibril 2 (mesh row 2), element 3
    lce_hist[q] = np.nan
    it, node, status = _newton_once(mesh, x, x.copy(), grips, lce_hist, lce, 50.0)
    assert it < 0 and status != CONVERGED
    assert node % mesh.nrow == 2 and node // mesh.nrow in (3, 4)
    # the same state without the NaN converges
    mesh, x, lce, grips = _tiny_state()
    it, _, status = _newton_once(mesh, x, x.copy(), grips, lce.copy(), lce, 50.0)
    assert it > 0 and status == CONVERGED and np.isfinite(x).all() and np.isfinite(lce).all()


def test_newton_stops_after_one_update_only_when_its_contraction_predicts_convergence():
    """Newton's error after an update dx is about c |dx|^2: with c measured on an earlier
    solve, one update from a start near the solution is enough (the iteration that would only
    show it was small is spared) and leaves the state within the tolerance; from a start far
    off, or with c not yet measured, Newton iterates as before (N-3)."""
    from fiber.numerics.solvers.implicit import CONVERGED, STEP_SCALARS
    mesh, x0, lce0, grips = _tiny_state()
    exact, lce_exact = x0.copy(), lce0.copy()
    assert _newton_once(mesh, exact, x0, grips, lce0.copy(), lce_exact, 50.0, tol=1e-13)[2] == CONVERGED
    scalars = np.zeros(1, STEP_SCALARS)
    far = x0.copy()  # the step moves the nodes by ~1e-3 um: far from the solution
    it, _, status = _newton_once(mesh, far, x0, grips, lce0.copy(), lce0.copy(), 50.0, tol=1e-6,
                                 scalars=scalars)
    assert status == CONVERGED and it >= 2 and scalars[0]["contraction"] > 0.0
    x = x0.copy()  # still far: the measured contraction does not stop it early
    it, _, status = _newton_once(mesh, x, x0, grips, lce0.copy(), lce0.copy(), 50.0, tol=1e-6,
                                 scalars=scalars.copy())
    assert status == CONVERGED and it >= 2 and np.abs(x - exact).max() < 1e-6
    near = exact + 1e-5 * np.random.default_rng(0).standard_normal(x0.size)  # |dx| ~ 2e-5 um
    for c, iterations in ((scalars, 1), (np.zeros(1, STEP_SCALARS), 2)):
        x, lce = near.copy(), lce_exact.copy()
        it, _, status = _newton_once(mesh, x, x0, grips, lce0.copy(), lce, 50.0, tol=1e-6,
                                     scalars=c)
        assert status == CONVERGED and it == iterations
        assert np.abs(x - exact).max() < 1e-6 and np.abs(lce - lce_exact).max() < 1e-6


@pytest.mark.parametrize("m", [2, 3])
def test_error_estimate_difference_is_the_leading_coefficient(m):
    """The local error estimate's highest divided difference through m + 1 unevenly spaced
    points of a degree-m polynomial is its leading coefficient, for every component."""
    from fiber.numerics.solvers.implicit import _highest_difference
    rng = np.random.default_rng(m)
    ts = np.cumsum(rng.uniform(1e-4, 3e-3, m + 1)) + 2.0
    coeffs = rng.normal(size=(m + 1, 5)) * np.logspace(m, 0, m + 1)[:, None]
    values = np.array([sum(c * t ** (m - d) for d, c in enumerate(coeffs)) for t in ts])
    hist = np.vstack([np.zeros((1, 5)), values[:m]])  # history starts at row 1
    out = np.empty(5)
    _highest_difference(ts, hist, 1, values[m], m, out)
    np.testing.assert_allclose(out, coeffs[0], rtol=1e-6)


def test_non_finite_trial_state_is_a_rejected_step():
    """A 1 s first step overflows exp((L - m)/lambda) of a stiff passive law (lambda = 6 nm):
    the default integrator retries with a smaller step instead of failing."""
    mesh, x, lce, grips = _tiny_state(TINY.replace(passive_lambda_um=0.006), 2.2)
    solver = make_integrator("default", mesh, h0_s=1.0, h_max_s=1.0)
    solver.start_phase(0.0, x, lce, grips, (-42.5, 42.5), None)
    solver.advance_past(0.01)
    assert solver.n_rejected >= 1 and solver.t <= 0.25
    assert np.isfinite(solver.x).all() and np.isfinite(solver.lce).all()


def test_step_size_underflow_is_a_simulation_error():
    """Desmin 16 orders stiffer than the rest (within the physical limits of P-4) leaves the
    step control no step size: the run stops with time, row and column, not a bare
    RuntimeError."""
    params = fiber.Params(n_myofibrils=4, n_sarcomeres=20, desmin_modulus_MPa=1.2e6,
                          desmin_filament_diameter_nm=1e6, myofibril_spacing_nm=0.1)
    with pytest.raises(fiber.SimulationError,
                       match=r"step size underflow.* at t = \S+ s, row \d+, column \d+") as exc:
        fiber.simulate(QUICK, params, fiber.Desmin(), seed=1)
    assert 0 < exc.value.time_s < 0.05
    assert 0 <= exc.value.row < 6 and 0 <= exc.value.column <= 20


def test_paper_scheme_blow_up_of_a_stiff_passive_stretch():
    """A real run that leaves the physical range: lambda = 50 nm makes the explicit passive
    term unstable at dt = 0.01 ms once the sarcomeres pass ~5.6 um; the default integrator
    completes the same run."""
    params = fiber.Params(n_myofibrils=4, n_sarcomeres=20, passive_lambda_um=0.05)
    stretch = fiber.PassiveStretch(sl_end_um=6.0)
    with pytest.raises(fiber.SimulationError,
                       match=r"non-physical element length.* at t = 0\.8\d* s, row \d+, column \d+") as exc:
        fiber.simulate(stretch, params, fiber.Desmin(), seed=1, integrator="paper")
    assert 1 <= exc.value.row <= 4 and 1 <= exc.value.column <= 20
    result = fiber.simulate(stretch, params, fiber.Desmin(), seed=1)
    assert result.summary["final_mean_sl_um"] > 5.6  # the stiff tendons take part of the stretch
    assert np.isfinite(result.time_series.stress_kPa).all()


def test_paper_scheme_stops_on_a_non_finite_contractile_length():
    """elastic_forces reads a NaN CE as a slack SE (max(0, NaN) = 0): it must stop the run."""
    mesh, x, lce, grips = _tiny_state()
    lce[2 * TINY.n_sarcomeres + 6] = np.nan  # myofibril 3 = mesh row 3, element 6
    solver = make_integrator("paper", mesh)
    solver.start_phase(0.0, x, lce, grips, (0.0, 0.0), 0.0)
    with pytest.raises(fiber.SimulationError, match=r"non-finite CE length.* row 3, column 7"):
        solver.advance_to(1e-4)


def test_check_names_a_non_finite_contractile_length():
    mesh, x, lce, _ = _tiny_state()
    lce[4] = np.inf  # myofibril 1 = mesh row 1, element 4
    with pytest.raises(fiber.SimulationError, match=r"CE length.*t = 0.5 s, row 1, column 5"):
        make_integrator("default", mesh).check(x, 0.5, lce)


def test_default_agrees_with_paper_scheme_through_the_whole_passive_stretch(small_params):
    """2.2 -> 5 um on the 4 x 20 fiber: the stress trace within 0.01 % and the stagger within 1 %
    (the 10 x 200 test in tests/test_numerics.py covers the stiff range only, for its cost)."""
    runs = {name: fiber.simulate(fiber.PassiveStretch(), small_params, fiber.Desmin(), seed=1,
                                 integrator=name) for name in ("default", "paper")}
    ref, ours = runs["paper"].time_series, runs["default"].time_series
    assert ref.mean_sl_um.iloc[0] < 2.3 and ref.mean_sl_um.iloc[-1] > 4.9
    np.testing.assert_allclose(ours.stress_kPa, ref.stress_kPa, rtol=1e-4, atol=1e-4 * ref.stress_kPa.max())
    np.testing.assert_allclose(ours.mean_stagger_um, ref.mean_stagger_um, rtol=1e-2,
                               atol=1e-2 * ref.mean_stagger_um.max())


def test_phase_end_is_not_overshot(small_params):
    """The step before the last sample of a stretch may pass the phase end (here by 10 ms);
    the state at the end must still be the one at the end, as in the paper scheme."""
    runs = {name: fiber.simulate(fiber.PassiveStretch(), small_params, fiber.Desmin(fraction=0.0),
                                 seed=3, integrator=name) for name in ("default", "paper")}
    ref, ours = (runs[k].time_series.iloc[-1] for k in ("paper", "default"))
    assert ours.mean_sl_um == pytest.approx(ref.mean_sl_um, abs=1e-5)
    assert ours.stress_kPa == pytest.approx(ref.stress_kPa, rel=5e-3)
    assert ours.mean_stagger_um == pytest.approx(ref.mean_stagger_um, rel=1e-3)


def test_paper_scheme_names_the_node_of_a_non_finite_force():
    """The solve spreads one NaN force to every node: the location is taken before it."""
    mesh, x, lce, grips = _tiny_state()
    x[6 * mesh.nrow + 3] = np.nan  # row 3, column 6
    solver = make_integrator("paper", mesh)
    solver.start_phase(0.0, x, lce, grips, (0.0, 0.0), None)
    with pytest.raises(fiber.SimulationError, match="non-finite nodal force") as exc:
        solver.advance_to(1e-4)
    assert exc.value.row == 3 and exc.value.column in (5, 6, 7)


@pytest.mark.parametrize("integrator", ["default", "paper"])
def test_non_finite_mesh_constant_is_a_parameter_error(integrator):
    """A 1 nm lambda: p_ij = tension x exp((m - SL)/lambda) = 0 x inf, from finite parameters."""
    params = TINY.replace(passive_lambda_um=0.001)
    with pytest.raises(fiber.ParameterError, match=r"mesh constant 'p' is not finite at row 1, element 0"):
        fiber.simulate(fiber.PassiveStretch(), params, fiber.Desmin(), seed=1, integrator=integrator)


def test_multirate_bound_reads_the_error_the_step_control_tests(benchmark_script):
    """benchmarks/multirate_bound.py on a history it can be checked by hand: one node moves as
    c t^3 (third divided difference c), so at uniform steps h its BDF2 error estimate is
    h_eff h (h + h_prev) c = 4/3 h^3 c, here exactly the tolerance; everything else is at rest."""
    from types import SimpleNamespace

    bound_cls = benchmark_script("multirate_bound").Bound
    h = 1e-3
    tolerances = SimpleNamespace(atol_um=1.0, pop_factor=1.0, h_max_s=1.0)
    integrator = SimpleNamespace(mesh=SimpleNamespace(nrow=1, n_elem=2, vmax=1e9),
                                 tolerances=tolerances, stimulation=lambda: (0.0, np.nan))
    bound = bound_cls(integrator)
    c = 0.75 / h ** 3
    for k in range(1, 6):
        t = k * h
        bound.add(t, np.array([0.0, c * t ** 3, 0.0]), np.zeros(2))
    out = bound.summary()
    assert out["steps_analysed"] == 2
    nodes, elements = out["nodes"], out["elements"]
    # nodes: r = (0, 1, 0) and two CEs at rest; a component at rest may step h_max = 1000 h
    assert nodes["ideal_per_component_x"] == pytest.approx(5 / (1 + 4 * h))
    # two-level: the moving node alone at h (1/5 of a full step), the rest 64x longer
    assert nodes["two_level_alpha1_x"] == pytest.approx(1 / (1 / 64 + 1 / 5))
    # elements: the two elements either side of the node carry +-1
    assert elements["ideal_per_component_x"] == pytest.approx(4 / (2 + 2 * h))
    assert elements["node_error_over_tol"]["median"] == pytest.approx(1.0)


def test_multirate_bound_replays_the_run_it_bounds(benchmark_script):
    """The recorded run takes the very steps of the unrecorded one (main() refuses otherwise),
    and the bounds are ordered: one step per component >= two levels >= two levels at a dearer
    fast part >= 1."""
    result = benchmark_script("multirate_bound").main(["--mesh", "4x20"])
    assert result["steps_analysed"] > 0.9 * result["steps"]
    for name in ("nodes", "elements"):
        r = result[name]
        assert r["ideal_per_component_x"] >= r["two_level_alpha1_x"] >= r["two_level_alpha4_x"] >= 1.0
    # a pop is local in element lengths, not in node positions
    assert result["elements"]["failing_at_4x_median"] < result["nodes"]["failing_at_4x_median"]
