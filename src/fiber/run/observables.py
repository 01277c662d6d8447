"""Quantities read off a state: lengths, Z-disk stagger (Simulations), grip forces, stresses."""

from __future__ import annotations

import numpy as np

from fiber.mesh import Mesh
from fiber.model.constitutive import desmin_extension_curve


def grid(x_flat: np.ndarray, mesh: Mesh) -> np.ndarray:
    """Flat node vector -> (rows, N+1) array."""
    return x_flat.reshape(mesh.n_elem + 1, mesh.nrow).T


def myofibril_rows(mesh: Mesh) -> np.ndarray:
    """Rows of myofibrils 1..R, in myofibril order."""
    rows = np.flatnonzero(mesh.ce_row >= 0)
    return rows[np.argsort(mesh.ce_row[rows])]


def sarcomere_lengths(x: np.ndarray, mesh: Mesh) -> np.ndarray:
    """(R, N) lengths of the myofibril elements [um]."""
    return np.diff(grid(x, mesh)[myofibril_rows(mesh)], axis=1)


def mean_sl(x: np.ndarray, mesh: Mesh, rows: np.ndarray | None = None) -> float:
    """Mean SL of the myofibrils [um]; ``rows``: :func:`myofibril_rows`, if already known."""
    rows = myofibril_rows(mesh) if rows is None else rows
    # the first and last node of each myofibril row, read from the flat vector
    first, last = x[rows], x[rows + mesh.n_elem * mesh.nrow]
    return float((last - first).mean() / mesh.n_elem)


def stagger_per_zdisk(x: np.ndarray, mesh: Mesh, neighbours: np.ndarray) -> np.ndarray:
    """|x_b - x_a| over every pair (a, b) of laterally adjacent myofibril rows (``neighbours``,
    ``Lattice.neighbours``), averaged per Z-disk column [um].

    ECM rows carry no Z-disks and are left out (M-14).
    """
    g = grid(x, mesh)
    return np.abs(g[neighbours[:, 1]] - g[neighbours[:, 0]]).mean(axis=0)


def tendon_forces(x: np.ndarray, v: np.ndarray, grips: np.ndarray, grip_velocity: np.ndarray,
                  mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Tension of the left and right tendon of every row [nN] (elastic + viscous)."""
    g, gv = grid(x, mesh), grid(v, mesh)
    left = mesh.t_k * (g[:, 0] - grips[0] - mesh.t_rest) + mesh.t_c * (gv[:, 0] - grip_velocity[0])
    right = mesh.t_k * (grips[1] - g[:, -1] - mesh.t_rest) + mesh.t_c * (grip_velocity[1] - gv[:, -1])
    return left, right


class Probe:
    """The observables above for one mesh, with its row indices worked out once: a run reads
    them at each of its ~250 samples, where recomputing the indices cost as much as the rest.
    Each returns exactly (bit for bit) what the function of the same name does."""

    def __init__(self, mesh: Mesh, neighbours: np.ndarray):
        self.mesh = mesh
        self.neighbours = neighbours
        self.active = mesh.ce_row >= 0
        self.rows = myofibril_rows(mesh)

    def mean_sl(self, x: np.ndarray) -> float:
        return mean_sl(x, self.mesh, self.rows)

    def stagger_per_zdisk(self, x: np.ndarray) -> np.ndarray:
        return stagger_per_zdisk(x, self.mesh, self.neighbours)

    def sarcomere_lengths_of(self, x: np.ndarray, myofibril: int) -> np.ndarray:
        """(N,) lengths of the elements of myofibril ``myofibril`` (1..R) [um]: one row of
        :func:`sarcomere_lengths`, without computing the others."""
        return np.diff(grid(x, self.mesh)[self.rows[myofibril - 1]])


def element_tensions(x: np.ndarray, v: np.ndarray, lce: np.ndarray, mesh: Mesh) -> np.ndarray:
    """(rows, N) tension of every body element: passive + viscous + SE [nN]."""
    g, gv = grid(x, mesh), grid(v, mesh)
    length = np.diff(g, axis=1)
    t = mesh.p * np.exp((length - mesh.m[:, None]) / mesh.lam) + mesh.c[:, None] * np.diff(gv, axis=1)
    t += mesh.lin_k[:, None] * (length - mesh.lin_rest)
    active = mesh.ce_row >= 0
    se = mesh.s * (length[active] - lce.reshape(-1, mesh.n_elem))
    t[active] += np.maximum(se, 0.0)
    return t


def link_forces(x: np.ndarray, mesh: Mesh) -> np.ndarray:
    """Longitudinal force each desmin link transmits between its two rows [nN] (Eq 1: the
    component along the fiber of the filament's tension; positive when b is ahead of a)."""
    links = mesh.links
    return links.k * desmin_extension_curve(x[links.b] - x[links.a] - links.offset, links.rest)


def ecm_links(mesh: Mesh) -> np.ndarray:
    """Boolean per desmin link: does it join a myofibril to an ECM row (a costamere)?"""
    links = mesh.links
    return (mesh.ce_row[links.a % mesh.nrow] < 0) | (mesh.ce_row[links.b % mesh.nrow] < 0)
