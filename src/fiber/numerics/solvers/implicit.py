"""Default integrator: adaptive variable-step BDF2 with Newton on the condensed nodal system.

The noninertial system ``A x' = F(x, t)`` is stiff (tendons, SE, desmin shear, the Eq 9
ramp) but its solution is slow, so an L-stable-ish implicit multistep method with error
control takes steps of milliseconds where the paper's explicit scheme needs 0.01 ms.

Each step solves ``A (x - x_hist)/h_eff = F(x)`` (BDF2 written as a backward-Euler-like
equation) by Newton's method. Every CE is condensed out: for a trial x its length follows
from a local scalar solve of its force-velocity law against its SE, and its consistent
tangent enters the nodal matrix ``A/h_eff + K``, which is SPD and banded (bandwidth = rows per
column) and is factored by a compiled banded Cholesky, or solved by conjugate gradients in the
mesh's sparse storage (:mod:`fiber.numerics.linalg`). The local truncation error is estimated
from divided differences of the step history (N-3).

The compiled step loop :func:`_advance` takes its inputs in bundles, as the kernels take the
mesh (:class:`fiber.mesh.Mesh`): the step history and the scalars carried from call to call
(:class:`StepState`, the scalars a record of :data:`STEP_SCALARS`), the error bounds
(:class:`Tolerances`), the grips and stimulation of the phase (:class:`Drive`), and the Newton
system (:class:`NewtonSystem`) with the preconditioner of its CG solve, whose type (None for
the banded Cholesky) numba reads when it compiles the loop. What a call did is counted in a
record of :data:`STATS`.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

import numpy as np
from numba import njit

from fiber.errors import ParameterError, StepSizeWarning
from fiber.numerics.kernels import (
    advance_contractile,
    assemble_implicit,
    first_bad_contractile,
    first_bad_length,
    first_non_finite,
)
from fiber.numerics.kernels import drive as drive_at
from fiber.numerics.linalg import cg as conjugate_gradients
from fiber.numerics.linalg import choose, multigrid, sparse
from fiber.numerics.linalg.banded import cholesky, solve
from fiber.numerics.linalg.vectors import copy_into
from fiber.numerics.solvers.base import MAX_LENGTH_UM, MIN_LENGTH_UM, Integrator

MIN_STEP_S = 1e-12  # a step this small after rejections means the state cannot be continued
CONTRACTION_MARGIN = 4.0  # on Newton's predicted error (the next solve's c may be larger)


# Outcome of one Newton solve (_newton's third return value) and how a failure reads.
# ERROR_TOO_LARGE is the other reason to reject an attempt.
CONVERGED, BAD_FORCE, NOT_SPD, BAD_UPDATE, NO_CONVERGENCE, BAD_CE, ERROR_TOO_LARGE, NO_CG = range(8)
_FAILURE = {
    NO_CG: "linear solve (CG) not converged",
    BAD_FORCE: "non-finite nodal force",
    NOT_SPD: "tangent matrix not positive definite",
    BAD_UPDATE: "non-finite Newton update",
    NO_CONVERGENCE: "Newton not converged (largest update)",
    BAD_CE: "non-finite CE length left of node",
    ERROR_TOO_LARGE: "local error estimate too large (largest)",
}
# Why _advance returned: target reached, or the run cannot continue.
DONE, UNDERFLOW, BAD_STATE, CHUNK = range(4)
# The step watch (issue of a collapsing step size, N-4): the compiled loop hands control back to
# Python after CHUNK_ATTEMPTS step attempts, so that a run whose steps collapse says so while it
# runs. Collapsed: a mean step below COLLAPSED_STEP_S over a chunk, 100 x below the paper's
# explicit 0.01 ms step (plausible values, pops included, average 1e-5-1e-3 s).
CHUNK_ATTEMPTS = 2000
COLLAPSED_STEP_S = 1e-7


class Tolerances(NamedTuple):
    """The bounds the step loop works to (:class:`ImplicitIntegrator`'s options)."""

    atol_um: float        # estimated local error of every node position and CE length
    newton_tol_um: float  # error left after Newton's last update
    max_newton: int       # Newton iterations per step attempt
    h_max_s: float        # largest step
    pop_factor: float     # multiplies atol_um and newton_tol_um while a sarcomere pops
    cg_rtol: float        # relative residual of a CG solve (sparse solvers only)
    cg_max_iter: int      # CG iterations per solve (sparse solvers only)
    chunk_attempts: int = CHUNK_ATTEMPTS  # step attempts per call of the step loop (the watch)


class Drive(NamedTuple):
    """The grips' motion and the stimulation of the current phase."""

    grips0_um: np.ndarray               # (2,) grip positions at t0_s
    grip_velocity_um_per_s: np.ndarray  # (2,)
    t0_s: float                         # start of the phase
    t_on_s: float                       # stimulation onset (NaN: none)
    t_off_s: float                      # stimulation end (NaN: still stimulated)
    capacity: np.ndarray                # (CEs,) fraction of P(t) each CE develops (M-22)


# The scalars the step loop carries from call to call, as a one-element record array: numba
# writes a record's fields in place, not a NamedTuple's.
STEP_SCALARS = np.dtype([
    ("n_points", np.int64),       # accepted steps in the history (1 to 3)
    ("h_s", np.float64),          # the next step size
    ("contraction", np.float64),  # Newton's quadratic contraction constant (0: not known)
    ("popping", np.bool_),        # over the last accepted step an active CE outran Vmax
])

# What one call of the step loop did, and the attempt that stopped it if it failed.
STATS = np.dtype([
    ("steps", np.int64),              # accepted
    ("rejected", np.int64),
    ("newton_iterations", np.int64),
    ("linear_iterations", np.int64),  # CG iterations (sparse solvers)
    ("popping_steps", np.int64),      # accepted at the pop tolerances
    ("fail_t_s", np.float64),         # time of the attempt that failed
    ("fail_node", np.int64),          # flat index of the node where it failed
    ("fail_reason", np.int64),        # key of _FAILURE (0: a state out of bounds)
    ("limit_node", np.int64),         # node whose error estimate set the last accepted step
])


class StepState(NamedTuple):
    """The last accepted steps (oldest first, at most 3) and the carried scalars, updated in
    place by :func:`_advance`."""

    t_s: np.ndarray       # (3,) times
    x_um: np.ndarray      # (3, nodes) positions
    lce_um: np.ndarray    # (3, CEs) CE lengths
    velocity: np.ndarray  # (nodes,) um/s over the newest step
    scalars: np.ndarray   # (1,) of STEP_SCALARS


class NewtonSystem(NamedTuple):
    """The matrix ``A/h + K`` of a Newton iteration (band storage, or ``ab`` and ``lk`` in
    the storage of :mod:`fiber.numerics.linalg.sparse`), its right-hand side ``res`` (the nodal
    forces, then the update) and the CG vectors ``work`` (4 x nodes; empty for the band)."""

    ab: np.ndarray
    lk: np.ndarray
    res: np.ndarray
    work: np.ndarray


class Trial(NamedTuple):
    """What one Newton solve works on: the trial positions, CE lengths and their slopes
    dLce/dL (updated in place), and the BDF combination of the history and the grips."""

    x: np.ndarray
    x_hist: np.ndarray
    lce: np.ndarray
    lce_hist: np.ndarray
    dlce: np.ndarray
    grips: np.ndarray
    grips_hist: np.ndarray


def newton_system(mesh, linear_solver: str):
    """The :class:`NewtonSystem` of ``linear_solver`` (``banded``, ``pcg`` or ``mg``) on
    ``mesh``, and its CG preconditioner (None for the banded Cholesky)."""
    n = mesh.nrow * (mesh.n_elem + 1)
    if linear_solver == "banded":
        return NewtonSystem(np.zeros((n, mesh.nrow + 1)), np.zeros(0), np.zeros(n),
                            np.zeros((0, 0))), None
    system = NewtonSystem(np.zeros((n, 2)), np.zeros(mesh.links.a.size), np.zeros(n),
                          np.zeros((4, n)))
    if linear_solver == "mg":
        return system, multigrid.build(mesh.nrow, mesh.n_elem + 1, mesh.links.a, mesh.links.b,
                                       mesh.links.k)
    return system, sparse.row_blocks(n)


@njit(cache=True, nogil=True)
def _newton(trial, h, p_act, capacity, tol_um, mesh, system, preconditioner, tolerances, scalars,
            stats):
    """Solve one implicit step of effective size ``h`` in place in ``trial`` to ``tol_um``,
    with at most ``tolerances.max_newton`` iterations. Each iteration's linear solve is the
    banded Cholesky if ``preconditioner`` is None, else CG with that preconditioner
    (:func:`fiber.numerics.linalg.cg.cg`), decided when numba compiles: each specialization
    holds one solver (the banded one no sparse code, which halves its compile time).

    Returns ``(iterations, node, status)``: iterations used (negative on failure), the flat
    index of the node where it failed (or of the largest update of the last iteration) and
    the outcome (``CONVERGED`` or the failure). A trial state is converged only if every
    nodal force, update and CE length is finite: a NaN compares false with everything, so a
    bare ``max`` of the updates would let it pass as a zero update (N-4).

    Converged means the error left after the last update is below ``tol_um``: either that
    update was (the error then is far smaller still), or Newton's quadratic contraction
    predicts it, ``c |dx|^2 < tol_um``, with ``c = |dx_k| / |dx_{k-1}|^2`` from the last two
    successive updates of any solve, kept in ``scalars[0].contraction`` (0: not known yet, or
    after a solve that did not converge). That spares the iteration whose only purpose is to
    show the previous one was small (N-3). CG iterations are added to
    ``stats[0].linear_iterations``.
    """
    # the bundles' arrays as locals: the loops below would otherwise take and drop a reference
    # at every access (see fiber.numerics.kernels.assemble_implicit)
    x, x_hist, lce, lce_hist, dlce, grips, grips_hist = trial
    ab, lk, res, work = system
    carried = scalars[0]
    max_iter = tolerances.max_newton
    worst = 0
    previous = 0.0
    for it in range(1, max_iter + 1):
        assemble_implicit(x, x_hist, grips, grips_hist, lce_hist, lce, h, p_act, capacity, mesh, res,
                          ab, lk, preconditioner is not None, dlce)
        bad = first_non_finite(res)
        if bad >= 0:
            return -it, bad, BAD_FORCE
        if preconditioner is None:
            bad = cholesky(ab)
            if bad >= 0:
                return -it, bad, NOT_SPD
            solve(ab, res)
        else:
            cg, node = conjugate_gradients.cg(ab, lk, mesh.links.a, mesh.links.b, mesh.nrow, res,
                                              work, tolerances.cg_rtol, tolerances.cg_max_iter,
                                              preconditioner)
            if cg < 0:
                reason = NOT_SPD if cg == conjugate_gradients.NOT_SPD else NO_CG
                return -it, max(0, node), reason
            stats[0].linear_iterations += cg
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
            carried.contraction = step / (previous * previous)
        c = carried.contraction
        converged = step < tol_um or (c > 0.0 and CONTRACTION_MARGIN * c * step * step < tol_um)
        previous = step
        if converged:
            advance_contractile(res, dlce, mesh, lce)  # res holds the last update
            bad = first_bad_contractile(lce, mesh)
            if bad >= 0:
                return -it, bad, BAD_CE
            return it, worst, CONVERGED
    carried.contraction = 0.0  # the contraction measured in the last steps did not hold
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
def _advance(state, stats, t_stop, exact, tolerances, drive, mesh, system, preconditioner):
    """Adaptive steps from the newest history point until ``t_stop``, compiled end to end.

    ``state``, ``tolerances``, ``drive`` and ``system`` come as plain tuples of their bundles'
    fields (``tuple(bundle)``) and are rebuilt here: numba types a NamedTuple argument in
    Python at every call (~2 us a field), a plain tuple in C, and this function is called at
    every sample time.

    ``state`` (:class:`StepState`) holds the last accepted steps and is updated in place. With
    ``exact`` the steps end exactly at ``t_stop`` (a phase end), otherwise at the first step
    past it (a sample time, read by dense output). ``stats[0]`` (:data:`STATS`) counts what
    the call did; ``drive`` (:class:`Drive`) gives the grips, the stimulation
    (:func:`~fiber.numerics.kernels.drive`) and each CE's capacity; ``system`` and ``preconditioner`` are the Newton
    solve's (:func:`_newton`). Returns ``DONE``, or ``UNDERFLOW`` / ``BAD_STATE`` with the
    ``fail_*`` fields of ``stats[0]`` set for the attempt that stops the run, or ``CHUNK``
    after ``tolerances.chunk_attempts`` attempts (call again to go on).
    While a sarcomere pops (``state.scalars[0].popping``: over the last accepted step some
    active CE lengthened faster than Vmax) both tolerances are multiplied by
    ``tolerances.pop_factor`` (N-3).
    """
    state = StepState(*state)
    tolerances = Tolerances(*tolerances)
    drive = Drive(*drive)
    system = NewtonSystem(*system)
    ht, hx, hl, vel, scalars = state.t_s, state.x_um, state.lce_um, state.velocity, state.scalars
    carried = scalars[0]
    counts = stats[0]
    grips0, gv, t0 = drive.grips0_um, drive.grip_velocity_um_per_s, drive.t0_s
    t_on, t_off = drive.t_on_s, drive.t_off_s
    atol, newton_tol = tolerances.atol_um, tolerances.newton_tol_um
    h_max, pop_factor = tolerances.h_max_s, tolerances.pop_factor
    nh = carried.n_points
    h = carried.h_s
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
    trial = Trial(x, x_hist, lce, lce_hist, dlce, g_new, g_hist)
    w = np.empty(3)
    dw = np.empty(3)
    ts = np.empty(4)
    attempts = 0
    while True:
        if attempts == tolerances.chunk_attempts:  # back to Python: the step watch
            carried.n_points, carried.h_s = nh, h
            return CHUNK
        attempts += 1
        t_n = ht[nh - 1]
        step = min(h, h_max)
        if exact:
            remaining = t_stop - t_n
            if remaining <= 1e-12:
                carried.n_points, carried.h_s = nh, h
                return DONE
            if remaining <= step:
                step = remaining
            elif remaining < 2.0 * step:
                step = remaining / 2.0
        elif t_n >= t_stop - 1e-12:
            carried.n_points, carried.h_s = nh, h
            return DONE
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
        p_act = drive_at(t_new, t_on, t_off, mesh.p0, mesh.tau_act, mesh.tau_relax)
        tight = pop_factor if carried.popping else 1.0
        it, node, reason = _newton(trial, h_eff, p_act, drive.capacity, newton_tol * tight, mesh,
                                   system, preconditioner, tolerances, scalars, stats)
        counts.newton_iterations += abs(it)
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
            limit = _ce_node(il, mesh) if il >= 0 and el > ex else ix
            if not err <= 1.0:  # NaN too
                accepted = False
                if err > 1.0:
                    factor = max(0.2, 0.9 * err ** (-1.0 / (order + 1)))
                reason = ERROR_TOO_LARGE
                node = limit
            else:
                counts.limit_node = limit
        if not accepted:
            counts.rejected += 1
            h = step * factor
            if h < MIN_STEP_S:
                counts.fail_t_s, counts.fail_node, counts.fail_reason = t_new, node, reason
                carried.n_points, carried.h_s = nh, h
                return UNDERFLOW
            continue
        bad = first_bad_length(x, mesh, MIN_LENGTH_UM, MAX_LENGTH_UM)
        if bad < 0:
            bad = first_bad_contractile(lce, mesh)
        if bad >= 0:
            counts.fail_t_s, counts.fail_node, counts.fail_reason = t_new, bad, 0
            ht[nh - 1] = t_new  # for the error message
            copy_into(x, hx[nh - 1])
            copy_into(lce, hl[nh - 1])
            carried.n_points, carried.h_s = nh, h
            return BAD_STATE
        for i in range(n):
            vel[i] = (x[i] - x_hist[i]) / h_eff
        if tight != 1.0:
            counts.popping_steps += 1
        if pop_factor != 1.0:  # at 1 the hot loop does not look for pops
            # a pop: an active CE lengthening faster than Vmax over the step (a passive CE
            # follows its sarcomere at whatever speed a stretch imposes)
            fastest = 0.0
            for q in range(n_ce):
                fastest = max(fastest, lce[q] - hl[nh - 1, q])
            carried.popping = p_act > 0.0 and fastest > mesh.vmax * step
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
        counts.steps += 1
        growth = 2.0 if err == 0.0 else min(2.0, max(0.2, 0.9 * err ** (-1.0 / (order + 1))))
        h = min(step * growth, h_max)


class ImplicitIntegrator(Integrator):
    """Adaptive BDF2 (order 1 on the first steps of a phase) with local error control.

    ``atol_um`` bounds the estimated local error of every node position and CE length;
    the default keeps fixed-end stress within 0.01 % and stagger within 1 % of the paper
    scheme (tests/test_integrators.py, benchmarks/integrators.py). Newton stops once the error
    left after its last update is below ``newton_tol_um``, 1/20 of ``atol_um``
    (N-3): shown by the update itself or predicted by the measured quadratic contraction
    (:func:`_newton`); the iteration error then sits far below the truncation error the step
    is accepted with.
    The whole step loop between two sample times runs compiled (:func:`_advance`).

    ``linear_solver`` is the solve of each Newton iteration (:mod:`fiber.numerics.linalg`):
    ``banded`` Cholesky, ``pcg`` (CG preconditioned by the row blocks, to a relative residual
    ``pcg_rtol``), ``mg`` (CG preconditioned by a multigrid V-cycle across the rows, same
    tolerance), or ``auto`` by the number of rows (N-7).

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
                 pcg_rtol: float = 1e-6, pcg_max_iter: int = 1000, pop_factor: float = 16.0,
                 max_steps: int | None = None):
        super().__init__(mesh)
        if max_steps is not None and not (isinstance(max_steps, int) and max_steps > 0):
            raise ParameterError(f"max_steps: must be a positive integer or None (got {max_steps!r})")
        self.max_steps = max_steps
        self._warned_at = 0  # attempts when the collapse was last reported
        if not (isinstance(pop_factor, (int, float)) and 0.0 < pop_factor < math.inf):
            raise ParameterError(f"pop_factor: must be a positive number (got {pop_factor!r})")
        self.linear_solver = choose(linear_solver, mesh.nrow)
        self.tolerances = Tolerances(
            atol_um=float(atol_um), newton_tol_um=float(newton_tol_um), max_newton=int(max_newton),
            h_max_s=float(h_max_s), pop_factor=float(pop_factor), cg_rtol=float(pcg_rtol),
            cg_max_iter=int(pcg_max_iter), chunk_attempts=CHUNK_ATTEMPTS)
        self.h0 = h0_s
        self.n_popping_steps = 0  # accepted steps taken at the pop tolerances
        self.n_linear_iterations = 0
        # the preconditioner's type picks the specialization of _advance (see _newton)
        self._system, self._preconditioner = newton_system(mesh, self.linear_solver)
        n = mesh.nrow * (mesh.n_elem + 1)
        n_ce = int((mesh.ce_row >= 0).sum()) * mesh.n_elem
        self._state = StepState(t_s=np.zeros(3), x_um=np.zeros((3, n)), lce_um=np.zeros((3, n_ce)),
                                velocity=np.zeros(n), scalars=np.zeros(1, STEP_SCALARS))
        self._stats = np.zeros(1, STATS)
        # what _advance is given: the constant bundles as plain tuples (see _advance)
        self._fields = (tuple(self._state), tuple(self.tolerances), tuple(self._system))

    @property
    def h(self) -> float:
        """The size of the next step, s."""
        return float(self._state.scalars[0]["h_s"])

    def start_phase(self, t0, x, lce, grips, grip_velocity, t_activation, t_relaxation=None):
        super().start_phase(t0, x, lce, grips, grip_velocity, t_activation, t_relaxation)
        self._restart(t0, self.x, self.lce)
        carried = self._state.scalars[0]
        carried["h_s"] = self.h0
        carried["contraction"] = 0.0  # a phase boundary is a kink: measure afresh
        carried["popping"] = False
        t_on, t_off = self.stimulation()
        self._drive = tuple(Drive(grips0_um=self.grips0, grip_velocity_um_per_s=self.grip_velocity,
                                  t0_s=float(t0), t_on_s=t_on, t_off_s=t_off,
                                  capacity=self.capacity))  # see _advance

    def _restart(self, t, x, lce):
        """Start the step history afresh at one point."""
        state = self._state
        state.t_s[0], state.x_um[0], state.lce_um[0] = t, x, lce
        state.scalars[0]["n_points"] = 1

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
        while True:
            stats[0] = 0
            t_before = self.t
            code = _advance(self._fields[0], stats, t_stop, exact, self._fields[1], self._drive,
                            self.mesh, self._fields[2], self._preconditioner)
            # one conversion of the record, not one numpy scalar per field (called per sample)
            done = dict(zip(STATS.names, stats[0].tolist()))
            self.n_popping_steps += done["popping_steps"]
            self.n_steps += done["steps"]
            self.n_rejected += done["rejected"]
            self.n_iterations += done["newton_iterations"]
            self.n_linear_iterations += done["linear_iterations"]
            state = self._state
            newest = int(state.scalars[0]["n_points"]) - 1
            self.t = float(state.t_s[newest])
            if code != CHUNK:
                break
            self._watch(self.t - t_before, done)
        self.x, self.lce = state.x_um[newest].copy(), state.lce_um[newest].copy()
        self.velocity = state.velocity.copy()
        if code == UNDERFLOW:
            self.fail(f"integration failed: step size underflow (h < {MIN_STEP_S:g} s), last "
                      f"attempt: {_FAILURE[done['fail_reason']]}", done["fail_t_s"],
                      done["fail_node"])
        if code == BAD_STATE:
            self.check(self.x, self.t, self.lce)  # raises: the same tests as _advance

    def _watch(self, advanced_s: float, done: dict) -> None:
        """After a chunk of attempts: say so when the steps have collapsed (once, then at every
        tenfold of attempts), and stop at ``max_steps`` (N-4)."""
        attempts = self.n_steps + self.n_rejected
        mean_step = advanced_s / max(done["steps"] + done["rejected"], 1)
        node = done["limit_node"] if done["steps"] else done["fail_node"]
        row, column = self.row_column(node)
        where = f"the error of the node at row {row}, column {column} sets the step"
        if self.max_steps is not None and attempts >= self.max_steps:
            self.fail(f"step budget exhausted ({attempts:,} attempts >= max_steps "
                      f"{self.max_steps:,}): mean step {mean_step:.3g} s, {where}", self.t, node)
        if mean_step < COLLAPSED_STEP_S and attempts >= 10 * self._warned_at:
            self._warned_at = attempts
            warnings.warn(StepSizeWarning(
                f"the step size collapsed: {attempts:,} step attempts by t = {self.t:.4g} s, "
                f"mean step {mean_step:.2g} s over the last {self.tolerances.chunk_attempts:,} (plausible runs "
                f"take 1e-5-1e-3 s), {where}; a parameter far outside its plausible range is the "
                "usual cause. The run goes on; Ctrl-C stops it"), stacklevel=2)

    def sample(self, t: float):
        """Dense output: the quadratic through the last three steps (the BDF2 interpolant)."""
        state = self._state
        nh = int(state.scalars[0]["n_points"])
        if abs(t - self.t) <= 1e-12 or nh < 2:
            return self.x, self.lce, self.velocity
        w, dw = np.empty(nh), np.empty(nh)
        _lagrange(state.t_s, nh, t, w, dw)
        x, lce, v = np.empty_like(self.x), np.empty_like(self.lce), np.empty_like(self.x)
        _combine(w, state.x_um, nh, x)
        _combine(w, state.lce_um, nh, lce)
        _combine(dw, state.x_um, nh, v)
        return x, lce, v
