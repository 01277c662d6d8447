"""Checks shared by the physics tests of every geometry and protocol."""

import numpy as np
import pytest

from fiber.run import observables as obs


def assert_force_balance(solver, rtol: float = 1e-6) -> None:
    """Summing the nodal equations left of any cut: the row tensions through every cross-section
    add up to the left grip's force, which equals the right grip's."""
    mesh, v = solver.mesh, solver.velocity
    tensions = obs.element_tensions(solver.x, v, solver.lce, mesh)  # (rows, N)
    left, right = obs.tendon_forces(solver.x, v, solver.grips_at(solver.t), solver.grip_velocity, mesh)
    assert np.allclose(tensions.sum(axis=0), left.sum(), rtol=rtol)
    assert right.sum() == pytest.approx(left.sum(), rel=rtol)
