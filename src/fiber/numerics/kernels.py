"""Compiled nodal force kernels of the noninertial equations of motion (Eqs 2-7).

At every node the element tensions and desmin forces balance (no inertia): for node j of a
row, ``T_{j+1} - T_j + desmin = 0`` with element tension
``T = PT(L) + c dL/dt + F_SE`` (Eq 5: the SE force equals the CE force, Eq 4). Node arrays
are flat (index ``j * nrow + r``, see :mod:`fiber.mesh`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fiber.model.constitutive import desmin_extension, passive_tension, solve_contractile
from fiber.numerics.linalg.banded import add_spring
from fiber.numerics.linalg.sparse import add_link, add_longitudinal

_JIT = dict(cache=True, nogil=True)


@njit(**_JIT)
def activation(t_active_s, p0, tau):
    """Eq 9: force capacity P(t) = t / (tau + t) P0 (zero before activation)."""
    if t_active_s <= 0.0:
        return 0.0
    return p0 * t_active_s / (tau + t_active_s)


@njit(**_JIT)
def drive(t_s, t_on_s, t_off_s, p0, tau_act, tau_relax):
    """Active capacity at time ``t_s``: Eq 9 from the stimulation onset ``t_on_s`` and, after
    stimulation ends at ``t_off_s``, an exponential fall with ``tau_relax`` (M-21).
    NaN onset: never stimulated (0); NaN end: still stimulated."""
    if t_on_s != t_on_s:
        return 0.0
    if t_off_s == t_off_s and t_s > t_off_s:
        return activation(t_off_s - t_on_s, p0, tau_act) * np.exp(-(t_s - t_off_s) / tau_relax)
    return activation(t_s - t_on_s, p0, tau_act)


@njit(**_JIT)
def assemble_implicit(x, x_hist, grips, grips_hist, lce_hist, lce, h, p_act, capacity, mesh, res,
                      ab, lk, sparse, dlce):
    """Residual and tangent of one implicit step ``A (x - x_hist)/h = F(x)``.

    ``res`` receives the net force on every node, ``ab`` (and ``lk``) the SPD matrix
    ``A/h + K`` (K the consistent stiffness with each CE condensed out) in band storage, or
    with ``sparse`` in the storage of :mod:`fiber.numerics.linalg.sparse`; ``lce`` the CE lengths
    solved for the sarcomere lengths of ``x`` (``lce`` on entry is the guess) and ``dlce``
    their slopes dLce/dL (:func:`advance_contractile`).
        ``capacity[q]`` is the fraction of ``p_act`` CE ``q`` can develop (M-22; the integrator's
    state, not the mesh's).
    """
    nrow = mesh.nrow
    n_el = mesh.n_elem
    # the mesh's arrays as locals: read through the tuple inside the loops, each access takes
    # and drops a reference (an atomic operation), ~10 % of the assembly
    t_k, t_c, t_rest, ce_row = mesh.t_k, mesh.t_c, mesh.t_rest, mesh.ce_row
    pp, mm, lam, lin_k, lin_rest, cc = mesh.p, mesh.m, mesh.lam, mesh.lin_k, mesh.lin_rest, mesh.c
    cap, lt_x, lt_y = capacity, mesh.lt_x, mesh.lt_y
    s_se, vmax, hill_a, g_max, kappa = mesh.s, mesh.vmax, mesh.hill_a, mesh.g_max, mesh.kappa
    res[:] = 0.0
    ab[:] = 0.0
    for r in range(nrow):
        # tendons: grip -> node 0 and node N -> grip
        if t_k[r] > 0.0:
            a = r
            length = x[a] - grips[0]
            rate = (length - (x_hist[a] - grips_hist[0])) / h
            res[a] -= t_k[r] * (length - t_rest[r]) + t_c[r] * rate
            ab[a, 0] += t_k[r] + t_c[r] / h
            b = n_el * nrow + r
            length = grips[1] - x[b]
            rate = (length - (grips_hist[1] - x_hist[b])) / h
            res[b] += t_k[r] * (length - t_rest[r]) + t_c[r] * rate
            ab[b, 0] += t_k[r] + t_c[r] / h
        q0 = ce_row[r] * n_el
        for e in range(n_el):
            a = e * nrow + r
            b = a + nrow
            length = x[b] - x[a]
            pt, dpt = passive_tension(length, pp[r, e], mm[r], lam[r, e])
            t = pt + lin_k[r] * (length - lin_rest[r, e])
            t += cc[r] * (length - (x_hist[b] - x_hist[a])) / h
            kt = dpt + lin_k[r] + cc[r] / h
            if q0 >= 0 and p_act <= 0.0:
                lce[q0 + e] = length  # inactive CE follows its sarcomere, SE unloaded
                dlce[q0 + e] = 1.0
            elif q0 >= 0:
                q = q0 + e
                lce[q], f, df = solve_contractile(
                    length, lce_hist[q], h, p_act * cap[q], s_se, lt_x, lt_y, vmax, hill_a,
                    g_max, kappa, lce[q])
                t += f
                kt += df
                dlce[q] = 1.0 - df / s_se  # the SE's share s/d of the condensed tangent
            res[a] += t
            res[b] -= t
            if sparse:
                add_longitudinal(ab, a, nrow, kt)
            else:
                add_spring(ab, a, b, kt)
    _desmin(x, mesh, res, ab, lk, sparse)


@njit(**_JIT)
def _desmin(x, mesh, res, ab, lk, sparse):
    """Desmin forces into ``res``; their tangents into ``ab`` (and ``lk``) unless it has no rows."""
    links = mesh.links
    for i in range(links.a.shape[0]):
        a = links.a[i]
        b = links.b[i]
        f, df = desmin_extension(x[b] - x[a] - links.offset[i], links.rest[i])
        res[a] += links.k[i] * f
        res[b] -= links.k[i] * f
        if sparse:
            add_link(ab, lk, i, a, b, links.k[i] * df)
        elif ab.shape[0]:
            add_spring(ab, a, b, links.k[i] * df)


@njit(**_JIT)
def elastic_forces(x, grips, lce, mesh, res):
    """Net non-viscous nodal force at state (x, lce): passive, SE (= CE), tendon, desmin."""
    nrow = mesh.nrow
    n_el = mesh.n_elem
    res[:] = 0.0
    for r in range(nrow):
        if mesh.t_k[r] > 0.0:
            res[r] -= mesh.t_k[r] * (x[r] - grips[0] - mesh.t_rest[r])
            b = n_el * nrow + r
            res[b] += mesh.t_k[r] * (grips[1] - x[b] - mesh.t_rest[r])
        q0 = mesh.ce_row[r] * n_el
        for e in range(n_el):
            a = e * nrow + r
            b = a + nrow
            length = x[b] - x[a]
            t = passive_tension(length, mesh.p[r, e], mesh.m[r], mesh.lam[r, e])[0]
            t += mesh.lin_k[r] * (length - mesh.lin_rest[r, e])
            if q0 >= 0:
                t += max(0.0, mesh.s * (length - lce[q0 + e]))
            res[a] += t
            res[b] -= t
    _desmin(x, mesh, res, np.empty((0, 1)), np.empty(0), False)


@njit(**_JIT)
def update_contractile(x, lce_hist, h, p_act, capacity, mesh, lce):
    """Implicit CE update for the sarcomere lengths of ``x`` (``lce`` in: guess, out: new);
    CE ``q`` develops ``p_act * capacity[q]`` (M-22)."""
    nrow = mesh.nrow
    n_el = mesh.n_elem
    for r in range(nrow):
        q0 = mesh.ce_row[r] * n_el
        if q0 < 0:
            continue
        for e in range(n_el):
            a = e * nrow + r
            length = x[a + nrow] - x[a]
            q = q0 + e
            if p_act <= 0.0:
                lce[q] = length
                continue
            lce[q] = solve_contractile(
                length, lce_hist[q], h, p_act * capacity[q], mesh.s, mesh.lt_x, mesh.lt_y,
                mesh.vmax, mesh.hill_a, mesh.g_max, mesh.kappa, lce[q])[0]


@njit(**_JIT)
def advance_contractile(dx, dlce, mesh, lce):
    """Move every CE length along its tangent for the node update ``dx``: lce += dLce/dL dL.

    The last Newton update of an implicit step is accepted without another assembly, so the
    CE lengths follow it linearly, as in Newton on the uncondensed system: their error is of
    the order of the nodal error Newton leaves (N-3), and the next step solves
    each CE afresh from them.
    """
    nrow = mesh.nrow
    n_el = mesh.n_elem
    for r in range(nrow):
        q0 = mesh.ce_row[r] * n_el
        if q0 < 0:
            continue
        for e in range(n_el):
            a = e * nrow + r
            lce[q0 + e] += dlce[q0 + e] * (dx[a + nrow] - dx[a])


@njit(**_JIT)
def damping_matrix(mesh, dt, ab):
    """``A + dt K_lin``: viscosity plus the linear tendon and desmin springs (paper scheme)."""
    nrow = mesh.nrow
    n_el = mesh.n_elem
    ab[:] = 0.0
    for r in range(nrow):
        end = mesh.t_c[r] + dt * mesh.t_k[r]
        ab[r, 0] += end
        ab[n_el * nrow + r, 0] += end
        for e in range(n_el):
            a = e * nrow + r
            add_spring(ab, a, a + nrow, mesh.c[r])
    links = mesh.links
    for i in range(links.a.shape[0]):
        add_spring(ab, links.a[i], links.b[i], dt * links.k[i])


@njit(**_JIT)
def grip_terms(mesh, dt, grip_velocity, res):
    """Right-hand-side terms of the paper scheme from the moving grips (viscous + implicit)."""
    nrow = mesh.nrow
    last = mesh.n_elem * nrow
    for r in range(nrow):
        w = mesh.t_c[r] + dt * mesh.t_k[r]
        res[r] += w * grip_velocity[0]
        res[last + r] += w * grip_velocity[1]


@njit(**_JIT)
def first_non_finite(v):
    """Index of the first entry of ``v`` that is NaN or infinite, or -1."""
    for i in range(v.shape[0]):
        if not np.isfinite(v[i]):
            return i
    return -1


@njit(**_JIT)
def first_bad_length(x, mesh, min_len, max_len):
    """Flat node index of the first non-finite position or element length outside the range."""
    nrow = mesh.nrow
    bad = first_non_finite(x)
    if bad >= 0:
        return bad
    for e in range(mesh.n_elem):
        for r in range(nrow):
            a = e * nrow + r
            length = x[a + nrow] - x[a]
            if not (min_len < length < max_len):
                return a + nrow
    return -1


@njit(**_JIT)
def first_bad_contractile(lce, mesh):
    """Flat index of the node right of the first CE whose length is not finite, or -1."""
    nrow = mesh.nrow
    n_el = mesh.n_elem
    for r in range(nrow):
        q0 = mesh.ce_row[r] * n_el
        if q0 < 0:
            continue
        for e in range(n_el):
            if not np.isfinite(lce[q0 + e]):
                return (e + 1) * nrow + r
    return -1
