"""Integrate the parts of a fiber that exchange no force separately, each with its own steps.

Rows joined by no desmin link are independent chains between the two grips, whose motion is
prescribed: the nodal system splits exactly into one system per connected group of rows. An
adaptive integrator then controls its step size per group, so a sarcomere popping in one
myofibril of a desmin-null fiber does not shrink the steps of the others (N-6).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fiber.errors import SimulationError
from fiber.mesh import Links, Mesh
from fiber.numerics.solvers.base import Integrator


def row_groups(mesh: Mesh) -> list[np.ndarray]:
    """Rows connected through desmin links, as sorted row arrays (ordered by first row)."""
    parent = list(range(mesh.nrow))

    def root(r: int) -> int:
        while parent[r] != r:
            parent[r] = parent[parent[r]]
            r = parent[r]
        return r

    # each pair of rows once: a 10 x 200 fiber has ~2,000 links between ~20 pairs of rows
    pairs = np.unique(np.stack([mesh.links.a % mesh.nrow, mesh.links.b % mesh.nrow], axis=1), axis=0)
    for a, b in pairs:
        ra, rb = root(int(a)), root(int(b))
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([root(r) for r in range(mesh.nrow)])
    return [np.flatnonzero(roots == r) for r in np.unique(roots)]


def submesh(mesh: Mesh, rows: np.ndarray) -> tuple[Mesh, np.ndarray, np.ndarray]:
    """The mesh of ``rows`` alone, with the flat node and CE indices of its unknowns in ``mesh``.

    ``rows`` must be closed under the links (a group of :func:`row_groups`).
    """
    nrow, n_el = mesh.nrow, mesh.n_elem
    position = np.full(nrow, -1)
    position[rows] = np.arange(rows.size)
    nodes = (np.arange(n_el + 1)[:, None] * nrow + rows[None, :]).ravel()
    active = rows[mesh.ce_row[rows] >= 0]
    ces = (mesh.ce_row[active][:, None] * n_el + np.arange(n_el)[None, :]).ravel()
    ce_row = np.full(rows.size, -1, dtype=mesh.ce_row.dtype)
    ce_row[position[active]] = np.arange(active.size)
    inside = np.isin(mesh.links.a % nrow, rows)
    links = mesh.links
    a, b = links.a[inside], links.b[inside]
    sub_links = Links(a=(a // nrow) * rows.size + position[a % nrow],
                      b=(b // nrow) * rows.size + position[b % nrow],
                      k=links.k[inside], rest=links.rest[inside], offset=links.offset[inside])
    per_row = {name: getattr(mesh, name)[rows] for name in
               ("p", "lam", "m", "c", "lin_k", "lin_rest", "t_k", "t_rest", "t_c")}
    sub = mesh._replace(nrow=int(rows.size), ce_row=ce_row, links=sub_links, **per_row)
    return sub, nodes, ces


class PartitionedIntegrator(Integrator):
    """One integrator per independent row group, presented as one integrator of the fiber."""

    def __init__(self, mesh: Mesh, make_part: Callable[[Mesh], Integrator],
                 groups: list[np.ndarray]):
        super().__init__(mesh)
        self.parts = []
        for rows in groups:
            sub, nodes, ces = submesh(mesh, rows)
            self.parts.append((make_part(sub), nodes, ces, rows))
        self.name = self.parts[0][0].name

    def start_phase(self, t0, x, lce, grips, grip_velocity, t_activation, t_relaxation=None):
        super().start_phase(t0, x, lce, grips, grip_velocity, t_activation, t_relaxation)
        for part, nodes, ces, rows in self.parts:
            self._call(rows, part.start_phase, t0, x[nodes], lce[ces], grips, grip_velocity,
                       t_activation, t_relaxation)

    def set_capacity(self, capacity: np.ndarray) -> None:
        super().set_capacity(capacity)
        for part, _, ces, _ in self.parts:  # each part's mesh holds a copy of its CEs
            part.set_capacity(capacity[ces])

    def advance_past(self, t: float) -> None:
        for part, _, _, rows in self.parts:
            self._call(rows, part.advance_past, t)
        self._gather(min(part.t for part, *_ in self.parts))

    def advance_to(self, t_end: float) -> None:
        for part, _, _, rows in self.parts:
            self._call(rows, part.advance_to, t_end)
        self._gather(t_end)

    def sample(self, t: float):
        x, lce, v = np.empty_like(self.x), np.empty_like(self.lce), np.empty_like(self.x)
        for part, nodes, ces, _ in self.parts:
            x[nodes], lce[ces], v[nodes] = part.sample(t)
        return x, lce, v

    def _gather(self, t: float) -> None:
        """The fiber's newest state and counters from the parts' (each at or past ``t``)."""
        self.t = t
        for part, nodes, ces, _ in self.parts:
            self.x[nodes], self.lce[ces], self.velocity[nodes] = part.x, part.lce, part.velocity
        self.n_steps = sum(part.n_steps for part, *_ in self.parts)
        self.n_rejected = sum(part.n_rejected for part, *_ in self.parts)
        self.n_iterations = sum(part.n_iterations for part, *_ in self.parts)
        self.n_linear_iterations = sum(getattr(part, "n_linear_iterations", 0) for part, *_ in self.parts)
        self.n_popping_steps = sum(getattr(part, "n_popping_steps", 0) for part, *_ in self.parts)

    @staticmethod
    def _call(rows: np.ndarray, method, *args) -> None:
        """Call a part's method; a failure names the row of the fiber, not of the part."""
        try:
            method(*args)
        except SimulationError as exc:
            raise SimulationError(exc.problem, exc.time_s, int(rows[exc.row]), exc.column) from None
