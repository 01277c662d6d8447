"""The paper's scheme (Eqs 6-7): solve for Z-disk velocities, then step positions explicitly.

Each step solves ``(A + dt K_lin) x' = b(x)`` with A the viscosity matrix and b the nodal
forces at the current state, then ``x += dt x'``. K_lin holds only the linear tendon and
desmin springs: without it the rigid translation of a row (damped only by the short tendons)
and the lateral shear modes between rows are unstable at dt = 0.01 ms (N-1).
As dt -> 0 this is the paper's A x' = b. Each CE is updated by a local backward-difference
solve of its force-velocity law against its SE (N-2).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fiber.errors import ParameterError
from fiber.numerics.kernels import (
    damping_matrix,
    drive,
    elastic_forces,
    first_bad_contractile,
    first_bad_length,
    first_non_finite,
    grip_terms,
    update_contractile,
)
from fiber.numerics.linalg.banded import cholesky, solve
from fiber.numerics.linalg.vectors import copy_into
from fiber.numerics.solvers.base import MAX_LENGTH_UM, MIN_LENGTH_UM, Integrator

BAD_FORCE, BAD_STATE = 1, 2  # what stopped _steps


@njit(cache=True, nogil=True)
def _steps(x, lce, t, n, dt, chol, grips0, gv, t0, t_on, t_off, capacity, mesh, work, lce_old):
    """Take ``n`` steps; returns (time, flat node index of a blow-up or -1, what failed).

    What failed: ``BAD_FORCE`` (a nodal force at time t is not finite; the solve would spread
    it to every node) or ``BAD_STATE`` (the state after the step fails ``Integrator.check``).
    """
    for _ in range(n):
        grips = grips0 + gv * (t - t0)
        elastic_forces(x, grips, lce, mesh, work)
        grip_terms(mesh, dt, gv, work)
        bad = first_non_finite(work)
        if bad >= 0:
            return t, bad, BAD_FORCE
        solve(chol, work)
        x += dt * work
        t += dt
        p_act = drive(t, t_on, t_off, mesh.p0, mesh.tau_act, mesh.tau_relax)
        copy_into(lce, lce_old)
        update_contractile(x, lce_old, dt, p_act, capacity, mesh, lce)
        bad = first_bad_length(x, mesh, MIN_LENGTH_UM, MAX_LENGTH_UM)
        if bad < 0:
            # a NaN CE length would pass as a slack SE (max(0, NaN) = 0) in elastic_forces
            bad = first_bad_contractile(lce, mesh)
        if bad >= 0:
            return t, bad, BAD_STATE
    return t, -1, 0


class PaperIntegrator(Integrator):
    """Fixed-step semi-explicit reference integrator (default dt = 1e-5 s, as in the paper)."""

    name = "paper"

    def __init__(self, mesh, dt_s: float = 1e-5):
        super().__init__(mesh)
        # The SE is the stiffest explicit element: forward Euler needs dt s / c < 2
        # (N-1). Refuse before any work rather than return an unstable result.
        c = mesh.c[mesh.ce_row >= 0].min() if (mesh.ce_row >= 0).any() else np.inf
        limit = 1.8 * c / mesh.s
        if not 0 < dt_s <= limit:
            raise ParameterError(
                f"integrator 'paper': dt_s = {dt_s:g} s is outside (0, {limit:.3g}] s, the explicit "
                "stability limit of the series elastic element (1.8 c/s); use a smaller dt_s "
                "or the default integrator")
        self.dt = dt_s
        n = mesh.nrow * (mesh.n_elem + 1)
        self._work = np.zeros(n)
        self._chol_dt = None

    def _factor(self, dt: float) -> None:
        if self._chol_dt == dt:
            return
        ab = np.zeros((self._work.size, self.mesh.nrow + 1))
        damping_matrix(self.mesh, dt, ab)
        bad = cholesky(ab)
        if bad >= 0:
            self.fail("integration failed: damping matrix A + dt K_lin not positive definite",
                      self.t, bad)
        self._chol, self._chol_dt = ab, dt

    def advance_to(self, t_end: float) -> None:
        span = t_end - self.t
        if span <= 0:
            return
        n = max(1, int(np.ceil(span / self.dt - 1e-9)))
        dt = span / n
        self._factor(dt)
        t, bad, what = _steps(self.x, self.lce, self.t, n, dt, self._chol, self.grips0,
                              self.grip_velocity, self.t0, *self.stimulation(), self.capacity,
                              self.mesh, self._work,
                              np.empty_like(self.lce))
        self.velocity = self._work.copy()
        self.n_steps += n
        self.t = t_end
        if what == BAD_FORCE:
            self.fail("integration failed: non-finite nodal force", t, bad)
        if what == BAD_STATE:
            self.check(self.x, t, self.lce)  # raises: the same tests as _steps
