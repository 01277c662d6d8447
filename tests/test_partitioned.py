"""Integrating independent row groups apart (fiber.numerics.solvers.partitioned, N-6)."""

import numpy as np
import pytest

import fiber
from fiber.mesh import build
from fiber.numerics.solvers import (
    ImplicitIntegrator,
    PaperIntegrator,
    PartitionedIntegrator,
    make_integrator,
)
from fiber.numerics.solvers.partitioned import row_groups

SMALL = fiber.Params(n_myofibrils=4, n_sarcomeres=20)
SHORT = fiber.FixedEnd(sl_activation_um=3.2, activation_duration_s=0.3)


def _mesh(mask_interfaces=()):
    """4 x 20 fiber with every link of the listed interfaces (0 = ECM-myofibril 1), no other."""
    mask = np.zeros((SMALL.n_myofibrils + 1, SMALL.n_sarcomeres - 1), bool)
    mask[list(mask_interfaces)] = True
    return build(SMALL, mask, 2.6, np.random.default_rng(3))


@pytest.mark.parametrize("interfaces, groups", [
    ((), [[0], [1], [2], [3], [4], [5]]),
    ((0, 1, 2, 3, 4), [[0, 1, 2, 3, 4, 5]]),
    ((1, 3), [[0], [1, 2], [3, 4], [5]]),
])
def test_rows_group_by_their_links(interfaces, groups):
    mesh, _ = _mesh(interfaces)
    assert [g.tolist() for g in row_groups(mesh)] == groups


def test_only_adaptive_integrators_are_partitioned():
    mesh, _ = _mesh((1, 3))
    assert isinstance(make_integrator("default", mesh), PartitionedIntegrator)
    assert isinstance(make_integrator("paper", mesh), PaperIntegrator)
    wt, _ = _mesh(range(5))
    assert isinstance(make_integrator("default", wt), ImplicitIntegrator)


def _drive(solver, mesh, init, t_end=0.2, samples=5):
    """Stretch 2.6 -> ~2.7 um while activated; the states at the sample times."""
    x = init.x.T.ravel().copy()
    lce = np.tile(init.sl, SMALL.n_myofibrils)
    solver.start_phase(0.0, x, lce, init.grips, (-10.0, 10.0), 0.0)
    out = []
    for t in np.linspace(t_end / samples, t_end, samples):
        solver.advance_past(t)
        out.append([v.copy() for v in solver.sample(t)])  # the paper scheme steps in place
    solver.advance_to(t_end + 0.01)
    out.append([solver.x.copy(), solver.lce.copy(), solver.velocity.copy()])
    return out


def test_split_fixed_step_scheme_is_the_whole_scheme():
    """With the same fixed steps, integrating the groups apart is exactly the whole system:
    checks the node, CE and link maps of the parts against the fiber's."""
    mesh, init = _mesh((1, 3))
    split = PartitionedIntegrator(mesh, PaperIntegrator, row_groups(mesh))
    for got, want in zip(_drive(split, mesh, init, 0.02), _drive(PaperIntegrator(mesh), mesh, init, 0.02)):
        for a, b in zip(got, want):
            np.testing.assert_array_equal(a, b)


def test_split_adaptive_integration_agrees_with_the_whole():
    mesh, init = _mesh((1, 3))
    split = make_integrator("default", mesh)
    for (xa, la, _), (xb, lb, _) in zip(_drive(split, mesh, init), _drive(ImplicitIntegrator(mesh), mesh, init)):
        assert np.abs(xa - xb).max() < 1e-4 and np.abs(la - lb).max() < 1e-4
    assert split.n_steps == sum(part.n_steps for part, *_ in split.parts)


def test_desmin_null_run_agrees_with_the_paper_scheme_on_the_descending_limb():
    runs = {k: fiber.simulate(SHORT, SMALL, fiber.Desmin(fraction=0.0), seed=2, integrator=k).summary
            for k in ("default", "paper")}
    assert runs["default"]["fixed_end_stress_kPa"] == pytest.approx(
        runs["paper"]["fixed_end_stress_kPa"], rel=1e-3)
    assert runs["default"]["final_mean_stagger_um"] == pytest.approx(
        runs["paper"]["final_mean_stagger_um"], rel=1e-2)


def test_a_failing_part_names_the_row_of_the_fiber():
    mesh, init = _mesh((1, 3))
    solver = make_integrator("default", mesh)
    x = init.x.T.ravel().copy()
    x[5 * mesh.nrow + 4] = np.nan  # row 4 (second row of the group [3, 4]), column 5
    lce = np.tile(init.sl, SMALL.n_myofibrils)
    with pytest.raises(fiber.SimulationError, match=r"row 4, column [45]"):
        solver.start_phase(0.0, x, lce, init.grips, (0.0, 0.0), None)
        solver.advance_to(0.01)
