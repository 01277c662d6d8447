"""What every integrator shares: phase bookkeeping, boundary motion, activation, blow-up checks."""

from __future__ import annotations

import numpy as np

from fiber.errors import ParameterError, SimulationError
from fiber.mesh import Mesh
from fiber.numerics.kernels import drive, first_bad_contractile, first_bad_length

# Element lengths outside this range are non-physical for any protocol here [um].
MIN_LENGTH_UM = 0.2
MAX_LENGTH_UM = 15.0


class Integrator:
    """Advances nodal positions ``x`` (flat) and CE lengths ``lce`` through one phase at a time."""

    name = "base"
    adaptive = False  # chooses its own steps, so independent parts gain from separate steps

    def __init__(self, mesh: Mesh):
        _check_mesh(mesh)
        self.mesh = mesh  # constant: what changes during a run is the integrator's own state
        # fraction of P(t) each CE can still develop, 1 = intact (M-22), in CE order
        self.capacity = np.ones(int((mesh.ce_row >= 0).sum()) * mesh.n_elem)
        self.t = 0.0  # s, the time of the state (start_phase sets it)
        self.n_steps = 0
        self.n_rejected = 0
        self.n_iterations = 0

    def start_phase(self, t0: float, x: np.ndarray, lce: np.ndarray, grips: np.ndarray,
                    grip_velocity: tuple[float, float], t_activation: float | None,
                    t_relaxation: float | None = None) -> None:
        """Begin a phase at ``t0``. Stimulation started at ``t_activation`` (None: not
        stimulated) and ended at ``t_relaxation`` (None: still on), M-21."""
        self.t = t0
        self.t0 = t0
        self.x = x.copy()
        self.lce = lce.copy()
        self.grips0 = np.asarray(grips, float).copy()
        self.grip_velocity = np.asarray(grip_velocity, float)
        self.t_activation = t_activation
        self.t_relaxation = t_relaxation
        self.velocity = np.zeros_like(x)

    def grips_at(self, t: float) -> np.ndarray:
        return self.grips0 + self.grip_velocity * (t - self.t0)

    def stimulation(self) -> tuple[float, float]:
        """(onset, end) of the stimulation for the compiled kernels, NaN for none."""
        return (np.nan if self.t_activation is None else float(self.t_activation),
                np.nan if self.t_relaxation is None else float(self.t_relaxation))

    def p_active(self, t: float) -> float:
        """Active capacity P(t) of an intact sarcomere [nN] (Eq 9, M-21)."""
        return drive(t, *self.stimulation(), self.mesh.p0, self.mesh.tau_act, self.mesh.tau_relax)

    def set_capacity(self, capacity: np.ndarray) -> None:
        """Set the fraction of P0 each CE can still develop (CE order; M-22)."""
        self.capacity[:] = capacity

    def advance_to(self, t_end: float) -> None:
        """Integrate until exactly ``t_end`` (a phase end)."""
        raise NotImplementedError

    def advance_past(self, t: float) -> None:
        """Integrate until at least ``t``; a step-size-controlled scheme may overshoot."""
        self.advance_to(t)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """State ``(x, lce, x')`` at a time ``t <= self.t`` of the current step."""
        return self.x, self.lce, self.velocity

    def check(self, x: np.ndarray, t: float, lce: np.ndarray | None = None) -> None:
        """Raise :class:`SimulationError` naming time, row and column of a blow-up.

        Checks that every position (and CE length, if given) is finite and every element length
        is within ``MIN_LENGTH_UM``-``MAX_LENGTH_UM`` (N-4).
        """
        bad = first_bad_length(x, self.mesh, MIN_LENGTH_UM, MAX_LENGTH_UM)
        if bad >= 0:
            what = "non-finite position" if not np.isfinite(x[bad]) else (
                f"non-physical element length (outside {MIN_LENGTH_UM}-{MAX_LENGTH_UM} um)")
            self.fail(f"integration failed: {what} left of node", t, bad)
        if lce is not None:
            bad = first_bad_contractile(lce, self.mesh)
            if bad >= 0:
                self.fail("integration failed: non-finite CE length left of node", t, bad)

    def row_column(self, node: int) -> tuple[int, int]:
        """(row, column) of flat node index ``node``."""
        return int(node) % self.mesh.nrow, int(node) // self.mesh.nrow

    def fail(self, message: str, t: float, node: int) -> None:
        """Raise :class:`SimulationError` at flat node index ``node``."""
        raise SimulationError(message, t, *self.row_column(node))


def _check_mesh(mesh: Mesh) -> None:
    """Refuse a mesh with a non-finite constant: finite parameters can still combine into one,
    e.g. Eq 3's p_ij = tension x exp((m - SL)/lambda) overflows for a lambda of a few nm."""
    arrays = {name: getattr(mesh, name) for name in mesh._fields if name != "links"}
    arrays.update({f"links.{name}": getattr(mesh.links, name) for name in mesh.links._fields})
    for name, value in arrays.items():
        value = np.asarray(value)
        if value.dtype.kind != "f":
            continue
        bad = np.argwhere(~np.isfinite(value))
        if bad.size:
            idx = [int(i) for i in bad[0]]
            where = ("" if not idx else f" at row {idx[0]}, element {idx[1]}" if len(idx) == 2
                     else f" at link {idx[0]}" if name.startswith("links.")
                     else f" at row {idx[0]}" if value.shape == (mesh.nrow,) else f" at index {idx[0]}")
            raise ParameterError(
                f"mesh constant '{name}' is not finite{where}: the parameters overflow in the "
                "mesh (e.g. exp((m - SL)/lambda) for a very small passive_lambda_um)")
