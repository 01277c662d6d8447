"""Peer baseline: the same fiber integrated with ``scipy.integrate.solve_ivp`` (BDF or Radau).

This is what a Python user would write without fiber's integrators: the noninertial nodal
equations as an explicit ODE in the node positions x and the CE lengths l,

    x' = A^-1 F(x, l, t)                       (Eqs 2-7; A the constant viscosity matrix)
    l' = Vmax w,  w = g^-1(F_SE / (P(t) LT(l)))  (the force-velocity law solved for the CE speed)

with F the elastic nodal forces (passive, SE, tendon, desmin), solved by one factor of A,
and the sparsity pattern of the Jacobian given to the solver so its finite-difference
Jacobian costs one right-hand side per column group. Where the CE has no capacity (before
activation, off the filament overlap) it follows its sarcomere, l' = L', as in fiber's own
integrators (N-2). The mesh, the protocol phases and the observables are fiber's,
so only the time integration differs. It is generous to the baseline: the elastic forces use
fiber's compiled kernel and A's factor is computed once.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.integrate import solve_ivp

import fiber
from fiber.mesh import build, lattice_of
from fiber.model.protocols import phases
from fiber.numerics.kernels import activation, damping_matrix, elastic_forces, grip_terms
from fiber.numerics.linalg.banded import cholesky, solve
from fiber.run import observables as obs


class PeerModel:
    """Right-hand side and Jacobian sparsity of the ODE form of one fiber."""

    def __init__(self, params: fiber.Params, desmin: fiber.Desmin, protocol, seed: int):
        fiber_rng, desmin_rng = (np.random.default_rng(s)
                                 for s in np.random.SeedSequence(seed).spawn(2))
        R, N = params.n_myofibrils, params.n_sarcomeres
        self.lattice = lattice_of(params)
        mask = desmin.mask_for(self.lattice.pair_distance, N, params.placement_sd_links, desmin_rng)
        self.mesh, self.init = build(params, mask, protocol.sl_start_um, fiber_rng, self.lattice)
        self.plan = phases(protocol, N, float(self.init.sl.mean()))
        self.area = R * params.derived().area_myofibril_um2
        m = self.mesh
        self.n = m.nrow * (N + 1)
        chol = np.zeros((self.n, m.nrow + 1))
        damping_matrix(m, 0.0, chol)  # A alone: viscosity of every element and tendon
        if cholesky(chol) >= 0:
            raise RuntimeError("viscosity matrix is not positive definite")
        self.chol = chol
        active = np.nonzero(m.ce_row >= 0)[0]
        # node indices (a, b) of every CE's sarcomere, in fiber's lce order (myofibril-major)
        e = np.arange(N)
        self.ce_a = (e[None, :] * m.nrow + active[:, None]).ravel()
        self.ce_b = self.ce_a + m.nrow
        self._work = np.zeros(self.n)

    # --- the ODE ---------------------------------------------------------------------
    def phase(self, grips0: np.ndarray, grip_velocity, t0: float, t_activation: float | None):
        self.grips0 = np.asarray(grips0, float)
        self.gv = np.asarray(grip_velocity, float)
        self.t0 = t0
        self.t_act = t_activation

    def grips(self, t: float) -> np.ndarray:
        return self.grips0 + self.gv * (t - self.t0)

    def velocities(self, t: float, x: np.ndarray, lce: np.ndarray) -> np.ndarray:
        w = self._work
        elastic_forces(x, self.grips(t), lce, self.mesh, w)
        grip_terms(self.mesh, 0.0, self.gv, w)  # viscous drag of the moving grips
        solve(self.chol, w)
        return w.copy()

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        m = self.mesh
        x, lce = y[:self.n], y[self.n:]
        v = self.velocities(t, x, lce)
        length = x[self.ce_b] - x[self.ce_a]
        rate = v[self.ce_b] - v[self.ce_a]
        p = 0.0 if self.t_act is None else activation(t - self.t_act, m.p0, m.tau_act)
        cap = p * np.interp(lce, m.lt_x, m.lt_y, left=0.0, right=0.0)
        f_se = m.s * np.maximum(length - lce, 0.0)
        dl = rate.copy()  # no capacity: the CE follows its sarcomere
        on = cap > 0.0
        g = f_se[on] / cap[on]
        wv = np.empty_like(g)
        short = g < 1.0  # Hill: g = (1 - u)/(1 + u/a), u = -w  ->  u = (1 - g)/(1 + g/a)
        wv[short] = -(1.0 - g[short]) / (1.0 + g[short] / m.hill_a)
        gm, k = m.g_max, m.kappa  # lengthening branch of M-2, flat at g_max
        gl = np.minimum(g[~short], gm)
        wv[~short] = np.where(gl >= gm, 1.0, (gl - 1.0) / ((gm - gl) * k + gm - 1.0))
        dl[on] = m.vmax * wv
        return np.concatenate([v, dl])

    def sparsity(self) -> sp.csr_matrix:
        """Structural nonzeros of d(rhs)/dy: A^-1 couples every node of a row, desmin
        couples neighbouring rows, and each CE enters its two nodes' forces."""
        m, n = self.mesh, self.n
        rows_of = np.arange(n) % m.nrow
        # dF/dx: along rows (elements, tendons) and across the links
        i = [np.arange(n)]
        j = [np.arange(n)]
        for off in (m.nrow, -m.nrow):
            k = np.arange(max(0, -off), min(n, n - off))
            i.append(k)
            j.append(k + off)
        i += [m.links.a, m.links.b]
        j += [m.links.b, m.links.a]
        n_ce = self.ce_a.size
        q = n + np.arange(n_ce)
        i += [self.ce_a, self.ce_b]  # a CE's SE force acts on its two nodes
        j += [q, q]
        dF = sp.csr_matrix((np.ones(sum(len(a) for a in i)), (np.concatenate(i), np.concatenate(j))),
                           shape=(n, n + n_ce))
        # A^-1 is dense within a row (A is tridiagonal per row; rows are not coupled by A)
        same_row = sp.csr_matrix(rows_of[:, None] == rows_of[None, :])
        dv = (same_row @ dF).astype(bool)
        # l' depends on its own state and on its sarcomere's two velocities
        pick = sp.csr_matrix((np.ones(2 * n_ce), (np.r_[np.arange(n_ce), np.arange(n_ce)],
                                                 np.r_[self.ce_a, self.ce_b])), shape=(n_ce, n))
        dl = ((pick @ dv) + sp.hstack([sp.csr_matrix((n_ce, n)), sp.eye(n_ce)])).astype(bool)
        return sp.vstack([dv, dl]).tocsr().astype(float)


def simulate_peer(protocol, params: fiber.Params | None = None, desmin: fiber.Desmin | None = None,
                  seed: int = 1, method: str = "BDF", rtol: float = 1e-6, atol: float = 2e-5) -> dict:
    """Run ``protocol`` with solve_ivp; returns the fixed-end stress, final stagger and cost."""
    params = params or fiber.Params()
    model = PeerModel(params, desmin or fiber.Desmin(), protocol, seed)
    m = model.mesh
    x = model.init.x.T.ravel().copy()
    lce = np.tile(model.init.sl, params.n_myofibrils)
    grips, t, t_act = model.init.grips.copy(), 0.0, None
    sparsity = model.sparsity()
    stress, n_rhs, n_jac, n_lu = [], 0, 0, 0
    wall0 = time.perf_counter()
    for phase in model.plan:
        if phase.active:
            t_act = t
        model.phase(grips, phase.grip_velocity_um_per_s, t, t_act)
        t_eval = t + phase.sample_times_s
        sol = solve_ivp(model.rhs, (t, t + phase.duration_s), np.concatenate([x, lce]),
                        method=method, t_eval=t_eval, jac_sparsity=sparsity, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
        n_rhs, n_jac, n_lu = n_rhs + sol.nfev, n_jac + sol.njev, n_lu + sol.nlu
        if phase.active:
            for k, tk in enumerate(sol.t):
                xs, ls = sol.y[:model.n, k], sol.y[model.n:, k]
                v = model.velocities(tk, xs, ls)
                left, right = obs.tendon_forces(xs, v, model.grips(tk), model.gv, m)
                myo = m.ce_row >= 0
                stress.append(0.5 * (left[myo].sum() + right[myo].sum()) / model.area)
        x, lce = sol.y[:model.n, -1].copy(), sol.y[model.n:, -1].copy()
        t = t + phase.duration_s
        grips = model.grips(t)
    return dict(method=method, wall_s=time.perf_counter() - wall0,
                fixed_end_stress_kPa=max(stress) if stress else float("nan"),
                final_mean_stagger_um=float(obs.stagger_per_zdisk(x, m, model.lattice.neighbours).mean()),
                n_rhs=int(n_rhs), n_jacobians=int(n_jac), n_lu=int(n_lu))
