"""Default integrator: adaptive variable-step BDF2 with Newton on the condensed nodal system.

The noninertial system ``A x' = F(x, t)`` is stiff (tendons, SE, desmin shear, the Eq 9
ramp) but its solution is slow, so an L-stable-ish implicit multistep method with error
control takes steps of milliseconds where the paper's explicit scheme needs 0.01 ms.

Each step solves ``A (x - x_hist)/h_eff = F(x)`` (BDF2 written as a backward-Euler-like
equation) by Newton's method. Every CE is condensed out: for a trial x its length follows
from a local scalar solve of its force-velocity law against its SE, and its consistent
tangent enters the nodal matrix ``A/h_eff + K``, which is SPD and banded (bandwidth = rows per
column) and is factored by a compiled banded Cholesky. The local truncation error is
estimated from divided differences of the step history (N-3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fiber.errors import ParameterError
from fiber.numerics.kernels import (
    advance_contractile,
    assemble_implicit,
    drive,
    first_bad_contractile,
    first_bad_length,
    first_non_finite,
)
from fiber.numerics.linalg import choose, multigrid
from fiber.numerics.linalg.banded import cholesky, solve
from fiber.numerics.linalg.sparse import NOT_SPD as PCG_NOT_SPD
from fiber.numerics.linalg.sparse import pcg
from fiber.numerics.linalg.vectors import copy_into
from fiber.numerics.solvers.base import MAX_LENGTH_UM, MIN_LENGTH_UM, Integrator

MIN_STEP_S = 1e-12  # a step this small after rejections means the state cannot be continued
CONTRACTION_MARGIN = 4.0  # on Newton's predicted error (the next solve's c may be larger)


# Outcome of one Newton solve (_newton's third return value) and how a failure reads.
# ERROR_TOO_LARGE is the other reason to reject an attempt.
CONVERGED, BAD_FORCE, NOT_SPD, BAD_UPDATE, NO_CONVERGENCE, BAD_CE, ERROR_TOO_LARGE, NO_PCG = range(8)
_FAILURE = {
    NO_PCG: "linear solve (PCG) not converged",
    BAD_FORCE: "non-finite nodal force",
    NOT_SPD: "tangent matrix not positive definite",
    BAD_UPDATE: "non-finite Newton update",
    NO_CONVERGENCE: "Newton not converged (largest update)",
    BAD_CE: "non-finite CE length left of node",
    ERROR_TOO_LARGE: "local error estimate too large (largest)",
}
# Why _advance returned: target reached, or the run cannot continue.
DONE, UNDERFLOW, BAD_STATE = range(3)


@njit(cache=True, nogil=True)
def _newton(x, x_hist, grips, grips_hist, lce_hist, lce, dlce, h, p_act, mesh, res, lin, levels,
            tol, max_iter, stats, contraction):
    """Solve one implicit step in place (``lin``: the linear solver's arrays; ``levels``: None
    for the banded Cholesky, else the multigrid hierarchy of the sparse solvers, empty for
    ``pcg``). ``levels is None`` is decided when numba compiles: the banded specialization
    holds no sparse solver, which halves its compile time.

    Returns ``(iterations, node, status)``: iterations used (negative on failure), the flat
    index of the node where it failed (or of the largest update of the last iteration) and
    the outcome (``CONVERGED`` or the failure). A trial state is converged only if every
    nodal force, update and CE length is finite: a NaN compares false with everything, so a
    bare ``max`` of the updates would let it pass as a zero update (N-4).

    Converged means the error left after the last update is below ``tol``: either that update
    was (the error then is far smaller still), or Newton's quadratic contraction predicts it,
    ``c |dx|^2 < tol``, with ``c = |dx_k| / |dx_{k-1}|^2`` from the last two successive updates
    of any solve, kept in ``contraction[0]`` (0: not known yet, or after a solve that did not
    converge). That spares the
    iteration whose only purpose is to show the previous one was small (N-3).
    """
    worst = 0
    previous = 0.0
    for it in range(1, max_iter + 1):
        ab, lk, work, rtol, max_cg = lin
        assemble_implicit(x, x_hist, grips, grips_hist, lce_hist, lce, h, p_act, mesh, res, ab, lk,
                          levels is not None, dlce)
        bad = first_non_finite(res)
        if bad >= 0:
            return -it, bad, BAD_FORCE
        if levels is None:
            bad = cholesky(ab)
            if bad >= 0:
                return -it, bad, NOT_SPD
            solve(ab, res)
        else:
            if levels.nrows.shape[0]:
                cg = multigrid.mgpcg(ab, lk, mesh.links.a, mesh.links.b, mesh.nrow, res, work,
                                     rtol, max_cg, levels)
            else:
                cg = pcg(ab, lk, mesh.links.a, mesh.links.b, mesh.nrow, res, work, rtol, max_cg)
            if cg < 0:
                node = max(0, int(work[5, 0]))
                return -it, node, NOT_SPD if cg == PCG_NOT_SPD else NO_PCG
            stats[3] += cg
        bad = first_non_finite(res)
        if bad >= 0:
            return -it, bad, BAD_UPDATE
        step = 0.0
        for i in range(x.shape[0]):
            x[i] += res[i]
            if abs(res[i]) > step:
                step = abs(res[i])
                worst = i
        if it > 1 and previous > 0.0:
            contraction[0] = step / (previous * previous)
        converged = step < tol or (contraction[0] > 0.0
                                   and CONTRACTION_MARGIN * contraction[0] * step * step < tol)
        previous = step
        if converged:
            advance_contractile(res, dlce, mesh, lce)  # res holds the last update
            bad = first_bad_contractile(lce, mesh)
            if bad >= 0:
                return -it, bad, BAD_CE
            return it, worst, CONVERGED
    contraction[0] = 0.0  # the contraction measured in the last steps did not hold
    return -max_iter, worst, NO_CONVERGENCE


@njit(cache=True, nogil=True)
def _lagrange(ts, n, t, w, dw):
    """Weights at t of the polynomial through ts[:n] (into w[:n]) and of its derivative
    (into dw[:n]): the predictor and the dense output."""
    for i in range(n):
        num = 1.0
        den = 1.0
        slope = 0.0
        for j in range(n):
            if j != i:
                num *= t - ts[j]
                den *= ts[i] - ts[j]
                part = 1.0
                for k in range(n):
                    if k != i and k != j:
                        part *= t - ts[k]
                slope += part
        w[i] = num / den
        dw[i] = slope / den


@njit(cache=True, nogil=True)
def _combine(w, hist, n, out):
    """out = sum_k w[k] hist[k] over the first n history points."""
    for i in range(out.shape[0]):
        v = w[0] * hist[0, i]
        for k in range(1, n):
            v += w[k] * hist[k, i]
        out[i] = v


@njit(cache=True, nogil=True)
def _highest_difference(ts, hist, first, new, m, out):
    """Componentwise highest divided difference through hist[first:first + m] and ``new``
    at times ts[:m + 1], into ``out``: sum_k y_k / prod_{j != k} (t_k - t_j), with the
    weights formed once for all components."""
    w = np.empty(m + 1)
    for k in range(m + 1):
        den = 1.0
        for j in range(m + 1):
            if j != k:
                den *= ts[k] - ts[j]
        w[k] = 1.0 / den
    for i in range(out.shape[0]):
        v = w[m] * new[i]
        for k in range(m):
            v += w[k] * hist[first + k, i]
        out[i] = v


@njit(cache=True, nogil=True)
def _largest(v):
    """(max |v|, index of its first occurrence), (0, -1) if v is empty; NaN wins."""
    big = 0.0
    at = -1
    for i in range(v.shape[0]):
        a = abs(v[i])
        if a != a:
            return a, i
        if at < 0 or a > big:
            big = a
            at = i
    return big, at


@njit(cache=True, nogil=True)
def _ce_node(q, mesh):
    """Flat index of the node right of the element of CE ``q`` (CE order: row, element)."""
    row = 0
    for r in range(mesh.nrow):
        if mesh.ce_row[r] == q // mesh.n_elem:
            row = r
            break
    return (q % mesh.n_elem + 1) * mesh.nrow + row


@njit(cache=True, nogil=True)
def _advance(ht, hx, hl, nh, h, t_stop, exact, atol, h_max, newton_tol, max_newton, grips0, gv,
             t0, t_on, t_off, mesh, vel, res, lin, levels, stats, fail, contraction, pop_factor,
             popping):
    """Adaptive steps from the newest history point until ``t_stop``, compiled end to end.

    The history ``(ht, hx, hl)[:nh]`` (oldest first, at most 3 points) holds the last accepted
    times, positions and CE lengths and is updated in place. With ``exact`` the steps end
    exactly at ``t_stop`` (a phase end), otherwise at the first step past it (a sample time,
    read by dense output). ``stats`` counts steps, rejections, Newton and PCG iterations and
    steps at the tighter tolerances of a pop;
    ``t_on``/``t_off`` bound the stimulation (:func:`~fiber.numerics.kernels.drive`, NaN for none).
    Returns ``(nh, h, code)``: ``DONE``, or ``UNDERFLOW`` /
    ``BAD_STATE`` with ``fail = (time, node, reason)`` of the attempt that stops the run.
    While a sarcomere pops (``popping[0]``: over the last accepted step some active CE
    lengthened faster than Vmax) both tolerances are multiplied by ``pop_factor``
    (N-3).
    """
    n = hx.shape[1]
    n_ce = hl.shape[1]
    x = np.empty(n)
    x_hist = np.empty(n)
    lce = np.empty(n_ce)
    lce_hist = np.empty(n_ce)
    dlce = np.empty(n_ce)
    dx = np.empty(n)
    dl = np.empty(n_ce)
    g_new = np.empty(2)
    g_hist = np.empty(2)
    w = np.empty(3)
    dw = np.empty(3)
    ts = np.empty(4)
    while True:
        t_n = ht[nh - 1]
        step = min(h, h_max)
        if exact:
            remaining = t_stop - t_n
            if remaining <= 1e-12:
                return nh, h, DONE
            if remaining <= step:
                step = remaining
            elif remaining < 2.0 * step:
                step = remaining / 2.0
        elif t_n >= t_stop - 1e-12:
            return nh, h, DONE
        t_new = t_n + step
        order = 1 if nh < 3 else 2
        if order == 1:
            copy_into(hx[nh - 1], x_hist)
            copy_into(hl[nh - 1], lce_hist)
            h_eff = step
            for i in range(2):
                g_hist[i] = grips0[i] + gv[i] * (t_n - t0)
        else:
            t_m = ht[nh - 2]
            r = step / (t_n - t_m)
            a1, a2 = (1 + r) ** 2 / (1 + 2 * r), -(r * r) / (1 + 2 * r)
            h_eff = step * (1 + r) / (1 + 2 * r)
            for i in range(n):
                x_hist[i] = a1 * hx[nh - 1, i] + a2 * hx[nh - 2, i]
            for i in range(n_ce):
                lce_hist[i] = a1 * hl[nh - 1, i] + a2 * hl[nh - 2, i]
            for i in range(2):
                g_hist[i] = (a1 * (grips0[i] + gv[i] * (t_n - t0))
                             + a2 * (grips0[i] + gv[i] * (t_m - t0)))
        for i in range(2):
            g_new[i] = grips0[i] + gv[i] * (t_new - t0)
        # predictor: extrapolate the history polynomial (a good Newton start)
        _lagrange(ht, nh, t_new, w, dw)
        _combine(w, hx, nh, x)
        _combine(w, hl, nh, lce)
        p_act = drive(t_new, t_on, t_off, mesh.p0, mesh.tau_act, mesh.tau_relax)
        tight = pop_factor if popping[0] > 0.0 else 1.0
        it, node, reason = _newton(x, x_hist, g_new, g_hist, lce_hist, lce, dlce, h_eff, p_act,
                                   mesh, res, lin, levels, newton_tol * tight, max_newton,
                                   stats, contraction)
        stats[2] += abs(it)
        accepted = it > 0
        factor = 0.25  # after a failed Newton or a non-finite trial state (N-4)
        err = 0.0  # first step of a phase: h0 is small by construction
        if accepted and nh > 1:
            m = order + 1  # points of history in the difference
            for k in range(m):
                ts[k] = ht[nh - m + k]
            ts[m] = t_new
            _highest_difference(ts, hx, nh - m, x, m, dx)
            _highest_difference(ts, hl, nh - m, lce, m, dl)
            if order == 1:  # backward Euler: LTE = h^2/2 y'' = h^2 DD2
                scale = step * step
            else:  # BDF2: LTE = h_eff * h (h + h_prev) / 6 * y''' = h_eff h (h + h_prev) DD3
                scale = h_eff * step * (t_new - ht[nh - 2])
            ex, ix = _largest(dx)
            el, il = _largest(dl)
            err = scale * max(ex, el) / (atol * tight)
            if not err <= 1.0:  # NaN too
                accepted = False
                if err > 1.0:
                    factor = max(0.2, 0.9 * err ** (-1.0 / (order + 1)))
                reason = ERROR_TOO_LARGE
                node = _ce_node(il, mesh) if il >= 0 and el > ex else ix
        if not accepted:
            stats[1] += 1
            h = step * factor
            if h < MIN_STEP_S:
                fail[0], fail[1], fail[2] = t_new, node, reason
                return nh, h, UNDERFLOW
            continue
        bad = first_bad_length(x, mesh, MIN_LENGTH_UM, MAX_LENGTH_UM)
        if bad < 0:
            bad = first_bad_contractile(lce, mesh)
        if bad >= 0:
            fail[0], fail[1], fail[2] = t_new, bad, 0
            ht[nh - 1] = t_new  # for the error message
            copy_into(x, hx[nh - 1])
            copy_into(lce, hl[nh - 1])
            return nh, h, BAD_STATE
        for i in range(n):
            vel[i] = (x[i] - x_hist[i]) / h_eff
        if tight != 1.0:
            stats[4] += 1
        if pop_factor != 1.0:  # at 1 the hot loop does not look for pops
            # a pop: an active CE lengthening faster than Vmax over the step (a passive CE
            # follows its sarcomere at whatever speed a stretch imposes)
            fastest = 0.0
            for q in range(n_ce):
                fastest = max(fastest, lce[q] - hl[nh - 1, q])
            popping[0] = 1.0 if p_act > 0.0 and fastest > mesh.vmax * step else 0.0
        if nh == 3:  # drop the oldest point
            for k in range(2):
                ht[k] = ht[k + 1]
                copy_into(hx[k + 1], hx[k])
                copy_into(hl[k + 1], hl[k])
            nh = 2
        ht[nh] = t_new
        copy_into(x, hx[nh])
        copy_into(lce, hl[nh])
        nh += 1
        stats[0] += 1
        growth = 2.0 if err == 0.0 else min(2.0, max(0.2, 0.9 * err ** (-1.0 / (order + 1))))
        h = min(step * growth, h_max)


class ImplicitIntegrator(Integrator):
    """Adaptive BDF2 (order 1 on the first steps of a phase) with local error control.

    ``atol_um`` bounds the estimated local error of every node position and CE length;
    the default keeps fixed-end stress within 0.01 % and stagger within 1 % of the paper
    scheme (tests/test_integrators.py, benchmarks/integrators.py). Newton stops once the error
    left after its last update is below ``newton_tol_um``, 1/20 of ``atol_um`` (N-3): shown by the update itself or predicted by the measured
    quadratic contraction
    (:func:`_newton`); the iteration error then sits far below the truncation error the step
    is accepted with.
    The whole step loop between two sample times runs compiled (:func:`_advance`).

    ``linear_solver`` is the solve of each Newton iteration (:mod:`fiber.numerics.linalg`): ``banded``
    Cholesky, ``pcg`` (row-block preconditioned CG to a relative residual ``pcg_rtol``), ``mg``
    (CG preconditioned by a multigrid V-cycle across the rows, same tolerance), or ``auto``
    by the number of rows (N-7).

    ``pop_factor`` multiplies both tolerances while a sarcomere pops (over the last accepted
    step some active CE lengthened faster than Vmax). The default 16 resolves each pop with ~40
    instead of ~100 steps: a wild-type run at 3.4 um takes 2.5x fewer steps and its stress
    agrees with the paper scheme over 20 seeds as well as at 1 (N-3); runs in
    which nothing pops are the same bit for bit at any factor. Below 1 it tightens them, for
    studies of single pops. ``n_popping_steps`` counts the steps taken at the pop tolerances.
    """

    name = "default"
    adaptive = True

    def __init__(self, mesh, atol_um: float = 2e-5, h0_s: float = 2e-5, h_max_s: float = 0.05,
                 newton_tol_um: float = 1e-6, max_newton: int = 12, linear_solver: str = "auto",
                 pcg_rtol: float = 1e-6, pcg_max_iter: int = 1000, pop_factor: float = 16.0):
        super().__init__(mesh)
        if not (isinstance(pop_factor, (int, float)) and 0.0 < pop_factor < math.inf):
            raise ParameterError(f"pop_factor: must be a positive number (got {pop_factor!r})")
        self.pop_factor = float(pop_factor)
        self.n_popping_steps = 0  # accepted steps taken at the pop tolerances
        self.linear_solver = choose(linear_solver, mesh.nrow)
        self.atol = atol_um
        self.h0 = h0_s
        self.h_max = h_max_s
        self.newton_tol = newton_tol_um
        self.max_newton = max_newton
        n = mesh.nrow * (mesh.n_elem + 1)
        n_ce = int((mesh.ce_row >= 0).sum()) * mesh.n_elem
        self._res = np.zeros(n)
        if self.linear_solver in ("pcg", "mg"):
            self._levels = (multigrid.build(mesh.nrow, mesh.n_elem + 1, mesh.links.a,
                                            mesh.links.b, mesh.links.k)
                            if self.linear_solver == "mg" else multigrid.empty())
            self._lin = (np.zeros((n, 2)), np.zeros(mesh.links.a.size), np.zeros((6, n)),
                         float(pcg_rtol), int(pcg_max_iter))
        else:
            self._levels = None  # the banded specialization of _advance (see _newton)
            self._lin = (np.zeros((n, mesh.nrow + 1)), np.zeros(0), np.zeros((0, 0)), 0.0, 0)
        self._ht = np.zeros(3)
        self._hx = np.zeros((3, n))
        self._hl = np.zeros((3, n_ce))
        self._nh = 0
        self._vel = np.zeros(n)
        self._stats = np.zeros(5, np.int64)
        self.n_linear_iterations = 0
        self._fail = np.zeros(3)
        self._contraction = np.zeros(1)  # Newton's quadratic contraction constant (_newton)
        self._popping = np.zeros(1)  # 1 while an active CE lengthens faster than Vmax (_advance)

    def start_phase(self, t0, x, lce, grips, grip_velocity, t_activation, t_relaxation=None):
        super().start_phase(t0, x, lce, grips, grip_velocity, t_activation, t_relaxation)
        self._restart(t0, self.x, self.lce)
        self.h = self.h0
        self._contraction[0] = 0.0  # a phase boundary is a kink: measure afresh
        self._popping[0] = 0.0

    def _restart(self, t, x, lce):
        """Start the step history afresh at one point."""
        self._ht[0], self._hx[0], self._hl[0] = t, x, lce
        self._nh = 1

    def advance_past(self, t: float) -> None:
        self._run(t, False)

    def advance_to(self, t_end: float) -> None:
        if self.t - t_end > 1e-12:
            # advance_past stepped beyond the phase end (its steps only have to reach a sample
            # time): bring the state back to t_end by the dense output, which is what the
            # samples between steps use, and restart the history there.
            x, lce, v = self.sample(t_end)
            self.x, self.lce, self.velocity, self.t = x, lce, v, t_end
            self._restart(t_end, x, lce)
            return
        self._run(t_end, True)
        self.t = t_end

    def _run(self, t_stop: float, exact: bool) -> None:
        stats = self._stats
        stats[:] = 0
        t_on, t_off = self.stimulation()
        self._nh, self.h, code = _advance(
            self._ht, self._hx, self._hl, self._nh, self.h, t_stop, exact, self.atol, self.h_max,
            self.newton_tol, self.max_newton, self.grips0, self.grip_velocity, self.t0, t_on, t_off,
            self.mesh, self._vel, self._res, self._lin, self._levels, stats, self._fail,
            self._contraction, self.pop_factor, self._popping)
        self.n_popping_steps += int(stats[4])
        self.n_steps += int(stats[0])
        self.n_rejected += int(stats[1])
        self.n_iterations += int(stats[2])
        self.n_linear_iterations += int(stats[3])
        newest = self._nh - 1
        self.t = float(self._ht[newest])
        self.x, self.lce = self._hx[newest].copy(), self._hl[newest].copy()
        self.velocity = self._vel.copy()
        if code == UNDERFLOW:
            t, node, reason = self._fail
            self.fail(f"integration failed: step size underflow (h < {MIN_STEP_S:g} s), last "
                      f"attempt: {_FAILURE[int(reason)]}", t, int(node))
        if code == BAD_STATE:
            self.check(self.x, self.t, self.lce)  # raises: the same tests as _advance

    def sample(self, t: float):
        """Dense output: the quadratic through the last three steps (the BDF2 interpolant)."""
        nh = self._nh
        if abs(t - self.t) <= 1e-12 or nh < 2:
            return self.x, self.lce, self.velocity
        w, dw = np.empty(nh), np.empty(nh)
        _lagrange(self._ht, nh, t, w, dw)
        x, lce, v = np.empty_like(self.x), np.empty_like(self.lce), np.empty_like(self.x)
        _combine(w, self._hx, nh, x)
        _combine(w, self._hl, nh, lce)
        _combine(dw, self._hx, nh, v)
        return x, lce, v

