"""Default integrator: adaptive variable-step BDF2 with Newton on the condensed nodal system.

The noninertial system ``A x' = F(x, t)`` is stiff (tendons, SE, desmin shear, the Eq 9
ramp) but its solution is slow, so an L-stable-ish implicit multistep method with error
control takes steps of milliseconds where the paper's explicit scheme needs 0.01 ms.

Each step solves ``A (x - x_hist)/h_eff = F(x)`` (BDF2 written as a backward-Euler-like
equation) by Newton's method. Every CE is condensed out: for a trial x its length follows
from a local scalar solve of its force-velocity law against its SE, and its consistent
tangent enters the nodal matrix ``A/h_eff + K``, which is SPD and banded (bandwidth = rows per
column) and is factored by a compiled banded Cholesky. The local truncation error is
estimated from divided differences of the step history (docs/model.md N-3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..banded import cholesky, solve
from ..kernels import (
    assemble_implicit,
    first_bad_contractile,
    first_non_finite,
    update_contractile,
)
from .base import Integrator

MIN_STEP_S = 1e-12  # a step this small after rejections means the state cannot be continued


# Outcome of one Newton solve (_newton's third return value) and how a failure reads.
CONVERGED, BAD_FORCE, NOT_SPD, BAD_UPDATE, NO_CONVERGENCE, BAD_CE = range(6)
_FAILURE = {
    BAD_FORCE: "non-finite nodal force",
    NOT_SPD: "tangent matrix not positive definite",
    BAD_UPDATE: "non-finite Newton update",
    NO_CONVERGENCE: "Newton not converged (largest update)",
    BAD_CE: "non-finite CE length left of node",
}


@njit(cache=True, nogil=True)
def _newton(x, x_hist, grips, grips_hist, lce_hist, lce, h, p_act, mesh, res, ab, tol, max_iter):
    """Solve one implicit step in place.

    Returns ``(iterations, node, status)``: iterations used (negative on failure), the flat
    index of the node where it failed (or of the largest update of the last iteration) and
    the outcome (``CONVERGED`` or the failure). A trial state is converged only if every
    nodal force, update and CE length is finite: a NaN compares false with everything, so a
    bare ``max`` of the updates would let it pass as a zero update (docs/model.md N-4).
    """
    worst = 0
    for it in range(1, max_iter + 1):
        assemble_implicit(x, x_hist, grips, grips_hist, lce_hist, lce, h, p_act, mesh, res, ab)
        bad = first_non_finite(res)
        if bad >= 0:
            return -it, bad, BAD_FORCE
        bad = cholesky(ab)
        if bad >= 0:
            return -it, bad, NOT_SPD
        solve(ab, res)
        bad = first_non_finite(res)
        if bad >= 0:
            return -it, bad, BAD_UPDATE
        step = 0.0
        for i in range(x.shape[0]):
            x[i] += res[i]
            if abs(res[i]) > step:
                step = abs(res[i])
                worst = i
        if step < tol:
            update_contractile(x, lce_hist, h, p_act, mesh, lce)
            bad = first_bad_contractile(lce, mesh)
            if bad >= 0:
                return -it, bad, BAD_CE
            return it, worst, CONVERGED
    return -max_iter, worst, NO_CONVERGENCE


def _divided_difference(ts: list[float], ys: list[np.ndarray]) -> np.ndarray:
    """Highest-order divided difference of (ts, ys), vector valued."""
    table = list(ys)
    for level in range(1, len(ts)):
        table = [(table[i + 1] - table[i]) / (ts[i + level] - ts[i]) for i in range(len(table) - 1)]
    return table[0]


class ImplicitIntegrator(Integrator):
    """Adaptive BDF2 (order 1 on the first steps of a phase) with local error control.

    ``atol_um`` bounds the estimated local error of every node position and CE length;
    the default keeps fixed-end stress within 0.01 % and stagger within 1 % of the paper
    scheme (tests/test_integrators.py, benchmarks/integrators.py). Newton stops once its
    largest update is below ``newton_tol_um``, 1/20 of ``atol_um`` (docs/model.md N-3): the
    iteration error then sits far below the truncation error the step is accepted with.
    """

    name = "default"

    def __init__(self, mesh, atol_um: float = 2e-5, h0_s: float = 2e-5, h_max_s: float = 0.05,
                 newton_tol_um: float = 1e-6, max_newton: int = 12):
        super().__init__(mesh)
        self.atol = atol_um
        self.h0 = h0_s
        self.h_max = h_max_s
        self.newton_tol = newton_tol_um
        self.max_newton = max_newton
        n = mesh.nrow * (mesh.n_elem + 1)
        self._res = np.zeros(n)
        self._ab = np.zeros((n, mesh.nrow + 1))

    def start_phase(self, t0, x, lce, grips, grip_velocity, t_activation):
        super().start_phase(t0, x, lce, grips, grip_velocity, t_activation)
        self._hist = [(t0, self.x.copy(), self.lce.copy())]  # newest last, at most 3
        self.h = self.h0

    def advance_past(self, t: float) -> None:
        while self.t < t - 1e-12:
            self._attempt(min(self.h, self.h_max))

    def sample(self, t: float):
        """Dense output: the quadratic through the last three steps (the BDF2 interpolant)."""
        if abs(t - self.t) <= 1e-12 or len(self._hist) < 2:
            return self.x, self.lce, self.velocity
        pts = self._hist
        ts = [p[0] for p in pts]
        w, dw = _lagrange_weights(ts, t)
        x = sum(wi * p[1] for wi, p in zip(w, pts))
        lce = sum(wi * p[2] for wi, p in zip(w, pts))
        v = sum(wi * p[1] for wi, p in zip(dw, pts))
        return x, lce, v

    def advance_to(self, t_end: float) -> None:
        if self.t - t_end > 1e-12:
            # advance_past stepped beyond the phase end (its steps only have to reach a sample
            # time): bring the state back to t_end by the dense output, which is what the
            # samples between steps use, and restart the history there.
            x, lce, v = self.sample(t_end)
            self.x, self.lce, self.velocity, self.t = x, lce, v, t_end
            self._hist = [(t_end, x, lce)]
            return
        while t_end - self.t > 1e-12:
            remaining = t_end - self.t
            h = min(self.h, self.h_max)
            if remaining <= h:
                h = remaining
            elif remaining < 2.0 * h:
                h = remaining / 2.0
            self._attempt(h)
        self.t = t_end

    def _attempt(self, h: float) -> None:
        hist = self._hist
        t_n, x_n, lce_n = hist[-1]
        t_new = t_n + h
        order = 1 if len(hist) < 3 else 2
        if order == 1:
            x_hist, lce_hist, h_eff = x_n, lce_n, h
            g_hist = self.grips_at(t_n)
        else:
            t_m, x_m, lce_m = hist[-2]
            w = h / (t_n - t_m)
            a1, a2 = (1 + w) ** 2 / (1 + 2 * w), -(w * w) / (1 + 2 * w)
            h_eff = h * (1 + w) / (1 + 2 * w)
            x_hist, lce_hist = a1 * x_n + a2 * x_m, a1 * lce_n + a2 * lce_m
            g_hist = a1 * self.grips_at(t_n) + a2 * self.grips_at(t_m)
        # predictor: extrapolate the history polynomial (a good Newton start)
        x = self._extrapolate(t_new, 1)
        lce = self._extrapolate(t_new, 2)
        it, node, status = _newton(x, x_hist, self.grips_at(t_new), g_hist, lce_hist, lce, h_eff,
                                   self.p_active(t_new), self.mesh, self._res, self._ab,
                                   self.newton_tol, self.max_newton)
        self.n_iterations += abs(it)
        if it < 0:  # a non-finite trial state is a rejected step like a diverged Newton (N-4)
            self._reject(h, 0.25, t_new, node, _FAILURE[status])
            return
        if len(hist) == 1:
            err = 0.0  # first step of a phase: h0 is small by construction
        else:
            pts = hist[-(order + 1):]
            ts = [p[0] for p in pts] + [t_new]
            dx = _divided_difference(ts, [p[1] for p in pts] + [x])
            dl = _divided_difference(ts, [p[2] for p in pts] + [lce])
            if order == 1:  # backward Euler: LTE = h^2/2 y'' = h^2 DD2
                scale = h * h
            else:  # BDF2: LTE = h_eff * h (h + h_prev) / 6 * y''' = h_eff h (h + h_prev) DD3
                scale = h_eff * h * (t_new - hist[-2][0])
            err = scale * max(np.abs(dx).max(), np.abs(dl).max() if dl.size else 0.0) / self.atol
        if not err <= 1.0:  # NaN too
            factor = max(0.2, 0.9 * err ** (-1.0 / (order + 1))) if err > 1.0 else 0.25
            ex, el = np.abs(dx), np.abs(dl)
            node = self.ce_node(int(el.argmax())) if el.size and el.max() > ex.max() else int(ex.argmax())
            self._reject(h, factor, t_new, node, "local error estimate too large (largest)")
            return
        self.check(x, t_new, lce)
        self.velocity = (x - x_hist) / h_eff
        self.x, self.lce, self.t = x, lce, t_new
        hist.append((t_new, x, lce))
        if len(hist) > 3:
            hist.pop(0)
        self.n_steps += 1
        growth = 2.0 if err == 0.0 else min(2.0, max(0.2, 0.9 * err ** (-1.0 / (order + 1))))
        self.h = min(h * growth, self.h_max)

    def _reject(self, h: float, factor: float, t: float, node: int, why: str) -> None:
        """Shrink the step after a failed attempt at time ``t``; stop once it underflows.

        ``node`` (flat index) and ``why`` say where and how the attempt failed; they name the
        location in the :class:`SimulationError` of a run that cannot continue.
        """
        self.n_rejected += 1
        self.h = h * factor
        if self.h < MIN_STEP_S:
            self.fail(f"integration failed: step size underflow (h < {MIN_STEP_S:g} s), last "
                      f"attempt: {why}", t, node)

    def _extrapolate(self, t: float, k: int) -> np.ndarray:
        """Lagrange extrapolation of history item ``k`` (1: x, 2: lce) to time t."""
        pts = self._hist
        if len(pts) == 1:
            return pts[0][k].copy()
        w, _ = _lagrange_weights([p[0] for p in pts], t)
        out = w[0] * pts[0][k]
        for wi, p in zip(w[1:], pts[1:]):
            out += wi * p[k]
        return out


def _lagrange_weights(ts: list[float], t: float) -> tuple[list[float], list[float]]:
    """Weights of the interpolating polynomial through ``ts`` and of its derivative at t."""
    w, dw = [], []
    for i, ti in enumerate(ts):
        others = [tj for j, tj in enumerate(ts) if j != i]
        den = math.prod(ti - tj for tj in others)
        w.append(math.prod(t - tj for tj in others) / den)
        dw.append(sum(math.prod(t - tk for tk in others if tk != tj) for tj in others) / den)
    return w, dw
