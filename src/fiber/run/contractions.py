"""Per-contraction observables of a lengthening protocol, and the damage law between contractions.

:class:`ContractionLog` follows an :class:`~fiber.model.protocols.Eccentric` run sample by sample.
Every sample gains the columns of :meth:`ContractionLog.observe` (longest sarcomere, fraction
overstretched, force through the desmin links and through the links into the ECM); every
contraction gets one row of peaks (:meth:`ContractionLog.table`). Between contractions it
applies the damage law of M-22: a sarcomere that passed the overstretch length
during a contraction keeps ``1 - damage_fraction`` of its active capacity from then on.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fiber.mesh import Mesh
from fiber.model.params import Params
from fiber.model.protocols import Eccentric, Phase
from fiber.run import observables as obs

# per-contraction columns the summary lists in full: (name, unit suffix)
BY_CONTRACTION = (("isometric_stress", "_kPa"), ("peak_stress", "_kPa"), ("max_sl", "_um"),
                  ("overstretched_fraction", ""), ("peak_stagger", "_um"),
                  ("peak_desmin_force", "_nN"), ("peak_ecm_link_force", "_nN"))


class ContractionLog:
    """Observables per sample and per contraction; the per-sarcomere active capacity."""

    def __init__(self, protocol: Eccentric, mesh: Mesh, params: Params):
        self.protocol = protocol
        self.mesh = mesh
        self.overstretch_um = protocol.overstretch_sl_um(params.lt_zero_long_um)
        self.ecm = obs.ecm_links(mesh)
        self.capacity = np.ones(int((mesh.ce_row >= 0).sum()) * mesh.n_elem)
        self.current = 0               # contraction being observed, 0 before the first
        self.rows: list[dict] = []
        self._sl: np.ndarray | None = None  # SLs of the last observed sample, (R, N)
        self._open: dict | None = None
        self._longest: np.ndarray | None = None  # per sarcomere, longest SL this contraction

    def observe(self, x: np.ndarray) -> dict:
        """Columns every sample of the run gains."""
        sl = obs.sarcomere_lengths(x, self.mesh)
        self._sl = sl
        f = np.abs(obs.link_forces(x, self.mesh))
        f_ecm = f[self.ecm]
        return dict(contraction=self.current, max_sl_um=float(sl.max()),
                    overstretched_fraction=float((sl > self.overstretch_um).mean()),
                    desmin_force_nN=float(f.sum()), ecm_link_force_nN=float(f_ecm.sum()),
                    ecm_link_force_max_nN=float(f_ecm.max()) if f_ecm.size else 0.0)

    def begin_phase(self, phase: Phase, solver) -> None:
        """Close the previous contraction (applying the damage law) when a new one starts."""
        if phase.contraction == self.current:
            return
        self._close(solver)
        self.current = phase.contraction
        self._open = dict(contraction=self.current, capacity_before=float(self.capacity.mean()),
                          isometric_stress_kPa=np.nan, stretch_end_stress_kPa=np.nan,
                          peak_stress_kPa=-np.inf, max_sl_um=0.0,
                          peak_stagger_um=0.0, peak_desmin_force_nN=0.0,
                          peak_ecm_link_force_nN=0.0, peak_ecm_link_force_max_nN=0.0)
        self._longest = np.zeros(self.capacity.size)

    def sample(self, phase: Phase, row: dict) -> None:
        """Fold one sample (its time-series ``row``, already observed) into its contraction."""
        c = self._open
        if c is None or phase.contraction != self.current:
            return
        np.maximum(self._longest, self._sl.ravel(), out=self._longest)
        c["peak_stress_kPa"] = max(c["peak_stress_kPa"], row["stress_kPa"])
        c["max_sl_um"] = max(c["max_sl_um"], row["max_sl_um"])
        c["peak_stagger_um"] = max(c["peak_stagger_um"], row["mean_stagger_um"])
        c["peak_desmin_force_nN"] = max(c["peak_desmin_force_nN"], row["desmin_force_nN"])
        c["peak_ecm_link_force_nN"] = max(c["peak_ecm_link_force_nN"], row["ecm_link_force_nN"])
        c["peak_ecm_link_force_max_nN"] = max(c["peak_ecm_link_force_max_nN"],
                                              row["ecm_link_force_max_nN"])
        if phase.name == "isometric":  # the last isometric sample is the force before the stretch
            c["isometric_stress_kPa"] = row["stress_kPa"]
        elif phase.name == "lengthening":
            c["stretch_end_stress_kPa"] = row["stress_kPa"]

    def _close(self, solver) -> None:
        c = self._open
        if c is None:
            return
        over = self._longest > self.overstretch_um
        c["overstretched_fraction"] = float(over.mean())
        if self.protocol.damage_fraction > 0 and over.any():
            self.capacity[over] *= 1.0 - self.protocol.damage_fraction
            solver.set_capacity(self.capacity)
        c["capacity_after"] = float(self.capacity.mean())
        self.rows.append(c)
        self._open = None

    def finish(self, solver) -> None:
        self._close(solver)

    def table(self) -> pd.DataFrame:
        """One row per contraction: peaks over its samples, overstretched fraction, capacity."""
        return pd.DataFrame(self.rows)

    def summary(self) -> dict:
        """Scalar outcomes of the protocol for the result's summary."""
        t = self.table()
        first, last = t.iloc[0], t.iloc[-1]
        return dict(
            n_contractions=int(len(t)),
            isometric_stress_first_kPa=float(first.isometric_stress_kPa),
            isometric_stress_last_kPa=float(last.isometric_stress_kPa),
            # the injury measure of the experiments: isometric force lost from first to last
            force_decline=float(1.0 - last.isometric_stress_kPa / first.isometric_stress_kPa),
            capacity_lost=float(1.0 - last.capacity_after),
            peak_stress_first_kPa=float(first.peak_stress_kPa),
            max_sl_um=float(t.max_sl_um.max()),
            overstretched_fraction_first=float(first.overstretched_fraction),
            overstretched_fraction_mean=float(t.overstretched_fraction.mean()),
            peak_stagger_first_um=float(first.peak_stagger_um),
            desmin_load_first_nN=float(first.peak_desmin_force_nN),
            ecm_link_load_first_nN=float(first.peak_ecm_link_force_nN),
            ecm_link_load_max_first_nN=float(first.peak_ecm_link_force_max_nN),
            # and every contraction's values, first to last (the contractions table in short)
            **{f"{name}_by_contraction{unit}": [float(v) for v in t[f"{name}{unit}"]]
               for name, unit in BY_CONTRACTION},
        )
