"""Run one protocol on one fiber: the library's main entry point."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from fiber._version import __version__
from fiber.errors import ParameterError, SimulationError
from fiber.mesh import build_fiber, lattice_of
from fiber.model import plausibility
from fiber.model.desmin import Desmin
from fiber.model.params import Params
from fiber.model.protocols import PROTOCOL_CLASSES, Eccentric, FixedEnd, PassiveStretch, phases
from fiber.numerics.memory import check_fits
from fiber.numerics.solvers import make_integrator
from fiber.numerics.stepping import step_phases
from fiber.provenance import source_fingerprint
from fiber.run import observables as obs
from fiber.run.contractions import ContractionLog
from fiber.run.result import Result

ProgressFn = Callable[[float], None]


def simulate(protocol: PassiveStretch | FixedEnd | Eccentric, params: Params | None = None,
             desmin: Desmin | str | float | None = None, seed: int = 0, integrator: str = "default",
             progress: ProgressFn | bool | None = None, record_positions: bool = False,
             **integrator_options) -> Result:
    """Simulate ``protocol`` on a fiber built from ``params`` with ``desmin`` links.

    ``params`` is a :class:`~fiber.Params` (``None``: the defaults); ``desmin`` a
    :class:`~fiber.Desmin`, ``"wt"``, ``"null"`` or a fraction of the links (``None``: wild
    type). ``seed`` determines everything random (lambda variation, link placement): the same
    inputs give bit-identical results. The lambda variation and the link placement use
    independent streams, so fibers of one seed are identical across desmin conditions.
    ``progress`` is a callback receiving the completed fraction, or True for a bar.
    ``record_positions`` stores every node's position at the stagger samples (the Result's
    ``positions`` and ``cross_section`` tables, for :mod:`fiber.run.animation`); off, both are empty.
    """
    if params is None:
        params = Params()
    elif not isinstance(params, Params):
        raise TypeError(f"params: expected a fiber.Params or None (got {type(params).__name__}); "
                        "build one with fiber.Params(name=value, ...)")
    desmin = Desmin.coerce(desmin)
    if not isinstance(protocol, PROTOCOL_CLASSES):
        raise TypeError("protocol must be PassiveStretch, FixedEnd or Eccentric, got "
                        f"{type(protocol).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed: must be a non-negative integer (got {seed!r})")
    seed = int(seed)
    R, N = params.n_myofibrils, params.n_sarcomeres
    lattice = lattice_of(params)
    check_fits(params, integrator, integrator_options.get("linear_solver", "auto"), lattice)
    trace_row = getattr(protocol, "trace_myofibril", None) or (
        (R + 1) // 2 if lattice.kind == "planar" else lattice.central_myofibril)
    if trace_row > R:
        raise ParameterError(f"protocol 'trace_myofibril': must be in 1..{R} (got {trace_row})")
    param_warnings = plausibility.parameter_warnings(params)
    plausibility.warn(param_warnings)
    mesh, init, mask = build_fiber(params, desmin, seed, protocol.sl_start_um, lattice)
    solver = make_integrator(integrator, mesh, **integrator_options)
    plan = phases(protocol, N, float(init.sl.mean()))
    contractions = ContractionLog(protocol, mesh, params) if isinstance(protocol, Eccentric) else None
    recorder = _Recorder(mesh, lattice, params, trace_row, record_positions,
                         extra=None if contractions is None else contractions.observe)
    bar = _progress(progress, sum(p.duration_s for p in plan))

    wall0 = time.perf_counter()
    x, lce, grips = init.state(R)
    recorder.record(0.0, "initial", 0.0, x, np.zeros_like(x), lce, grips, np.zeros(2), True, False)
    recorder.snapshot("sl_initial_um", x)

    def at_phase_start(phase, t, x):
        if phase.stimulation == "start":
            recorder.activation_start = t
            if "sl_activation_um" not in recorder.snapshots:
                recorder.snapshot("sl_activation_um", x)
            recorder.trace(t, x)

    try:
        before_phase = None if contractions is None else (lambda phase: contractions.begin_phase(phase, solver))
        for phase, k, t_sample, ts, xs, lces, vs in step_phases(plan, solver, x, lce, grips, before_phase,
                                                                at_phase_start):
            row = recorder.record(t_sample, phase.name, ts, xs, vs, lces, solver.grips_at(t_sample),
                                  solver.grip_velocity, bool(phase.stagger_at[k]), bool(phase.trace_at[k]))
            if contractions is not None:
                contractions.sample(phase, row)
            if bar:
                bar(t_sample)
        x = solver.x
        recorder.snapshot("sl_final_um", x)
        if contractions is not None:
            contractions.finish(solver)
    except ArithmeticError as exc:  # a division by zero or an overflow in a compiled kernel
        raise SimulationError(
            f"arithmetic fault in the model's equations ({type(exc).__name__}: {exc}); "
            + _suspects(param_warnings), solver.t) from None
    wall = time.perf_counter() - wall0
    if bar:
        bar(None)

    summary = recorder.summary(protocol)
    tables = recorder.tables(mesh, init)
    if contractions is not None:
        tables["contractions"] = contractions.table()
        # which sarcomeres the damage law reached (same order as the table: myofibril, sarcomere)
        tables["sarcomeres"]["capacity_final"] = contractions.capacity
        summary.update(contractions.summary())
    found = plausibility.result_warnings(recorder.time_series(), recorder.snapshots["sl_final_um"],
                                         params)
    plausibility.warn(found)
    summary.update(
        protocol=protocol.kind, seed=seed, desmin=desmin.label, desmin_fraction=desmin.fraction,
        placement=desmin.placement, n_links=int(mask.sum()),
        n_myofibrils=R, n_sarcomeres=N, geometry=params.geometry, integrator=integrator, wall_s=wall,
        n_steps=solver.n_steps, n_rejected=solver.n_rejected, version=__version__,
        source_fingerprint=source_fingerprint(), warnings=param_warnings + found,
    )
    return Result(protocol=protocol, params=params, desmin=desmin, seed=seed,
                  integrator=integrator, summary=summary, version=__version__, **tables)


def _suspects(param_warnings: list[str]) -> str:
    """What to look at when a run faults: the parameters outside their plausible ranges."""
    if not param_warnings:
        return "no parameter is outside its plausible range (please report this run)"
    return "parameters outside their plausible ranges: " + "; ".join(param_warnings)


def _progress(progress, total_s: float):
    if not progress:
        return None
    if callable(progress):
        return lambda t: progress(1.0 if t is None else t / total_s)
    from tqdm.auto import tqdm
    bar = tqdm(total=round(total_s, 3), unit="s sim", desc="simulating", leave=False)

    def update(t):
        if t is None:
            bar.close()
        else:
            bar.update(round(t, 3) - bar.n)
    return update


class _Recorder:
    """Collects the observables at sample times into tidy rows."""

    def __init__(self, mesh, lattice, params: Params, trace_row: int,
                 record_positions: bool = False,
                 extra: Callable[[np.ndarray], dict] | None = None):
        """``extra(x)`` returns a protocol's own columns of the time series at positions ``x``."""
        self.mesh = mesh
        self.lattice = lattice
        self.probe = obs.Probe(mesh, lattice.neighbours)  # row indices worked out once per run
        d = params.derived()
        self.area = params.n_myofibrils * d.area_myofibril_um2
        self.stress_force = params.stress_force
        self.trace_row = trace_row
        self.rows: list[dict] = []
        self._time_series: pd.DataFrame | None = None
        self.stagger_rows: list[pd.DataFrame] = []
        self.trace_rows: list[pd.DataFrame] = []
        self.position_rows: list[tuple] | None = [] if record_positions else None
        self.snapshots: dict[str, np.ndarray] = {}
        self.activation_start: float | None = None
        self.extra = extra

    def record(self, t, phase, t_phase, x, v, lce, grips, grip_velocity, stagger, trace):
        mesh, probe = self.mesh, self.probe
        left, right = obs.tendon_forces(x, v, grips, grip_velocity, mesh)
        f_myo = 0.5 * (left[probe.active].sum() + right[probe.active].sum())
        f_tot = 0.5 * (left.sum() + right.sum())
        per_zdisk = probe.stagger_per_zdisk(x)
        sl = probe.mean_sl(x)
        row = dict(
            t_s=t, phase=phase, t_phase_s=t_phase,
            t_activation_s=np.nan if self.activation_start is None else t - self.activation_start,
            mean_sl_um=sl, grip_separation_um=grips[1] - grips[0],
            force_myofibril_nN=f_myo, force_total_nN=f_tot,
            stress_myofibril_kPa=f_myo / self.area, stress_total_kPa=f_tot / self.area,
            mean_stagger_um=float(per_zdisk.mean()),
        )
        row["stress_kPa"] = row[f"stress_{self.stress_force}_kPa"]
        if self.extra is not None:
            row.update(self.extra(x))
        self.rows.append(row)
        if stagger:
            self.stagger_rows.append((t, phase, row["t_activation_s"], sl, per_zdisk))
            if self.position_rows is not None:
                # float32: ~6e-5 um steps at 600 um, far below any SL change drawn
                self.position_rows.append((t, phase, row["t_activation_s"],
                                           obs.grid(x, mesh).astype(np.float32)))
        if trace:
            self.trace(t, x)
        return row

    def trace(self, t, x):
        sl = self.probe.sarcomere_lengths_of(x, self.trace_row)
        self.trace_rows.append((t, t - (self.activation_start or 0.0), sl))

    def snapshot(self, name, x):
        self.snapshots[name] = obs.sarcomere_lengths(x, self.mesh)

    def time_series(self) -> pd.DataFrame:
        """The recorded rows as the Result's time-series table, built once after the run (from
        ~260 dicts it costs ~2.5 ms, and the summary, the tables and the checks all read it)."""
        if self._time_series is None or len(self._time_series) != len(self.rows):
            self._time_series = pd.DataFrame(self.rows)
        return self._time_series

    def summary(self, protocol) -> dict:
        # on the columns as arrays: pandas' row selections took ~5 ms of a 0.15 s run (the
        # maxima skip NaN, as pandas' do)
        ts = self.time_series()
        col = {name: ts[name].to_numpy() for name in ts.columns}
        out = dict(final_mean_stagger_um=float(col["mean_stagger_um"][-1]),
                   final_mean_sl_um=float(col["mean_sl_um"][-1]))
        final_sl = self.snapshots["sl_final_um"]
        out["final_sl_cv"] = float(final_sl.std() / final_sl.mean())
        if isinstance(protocol, FixedEnd):
            act = col["phase"] == "activation"
            stress = col["stress_kPa"][act]
            peak = np.nanmax(stress)
            out.update(
                fixed_end_stress_kPa=float(peak),
                fixed_end_force_nN=float(peak * self.area),
                fixed_end_stress_myofibril_kPa=float(np.nanmax(col["stress_myofibril_kPa"][act])),
                fixed_end_stress_total_kPa=float(np.nanmax(col["stress_total_kPa"][act])),
                time_of_peak_s=float(col["t_activation_s"][act][np.nanargmax(stress)]),
                final_stress_kPa=float(col["stress_kPa"][-1]),
                passive_stress_at_activation_kPa=float(col["stress_kPa"][~act][-1]),
            )
        return out

    def tables(self, mesh, init) -> dict[str, pd.DataFrame]:
        lattice = self.lattice
        rows = lattice.myofibril_rows
        R, N = rows.size, mesh.n_elem
        sarcomeres = pd.DataFrame(dict(
            myofibril=np.repeat(np.arange(1, R + 1), N), sarcomere=np.tile(np.arange(1, N + 1), R),
            lambda_um=mesh.lam[rows].ravel(), p_nN=mesh.p[rows].ravel(),
            **{k: v.ravel() for k, v in self.snapshots.items()}))
        final = self.snapshots["sl_final_um"]
        myofibrils = pd.DataFrame(dict(
            myofibril=np.arange(1, R + 1), y_um=lattice.y_um[rows], z_um=lattice.z_um[rows],
            ecm_distance=lattice.row_distance[rows],
            end_sl_final_um=0.5 * (final[:, 0] + final[:, -1]), sl_final_mean_um=final.mean(axis=1)))
        n_z = N + 1
        stagger = pd.DataFrame(dict(
            t_s=np.repeat([s[0] for s in self.stagger_rows], n_z),
            phase=np.repeat([s[1] for s in self.stagger_rows], n_z),
            t_activation_s=np.repeat([s[2] for s in self.stagger_rows], n_z),
            mean_sl_um=np.repeat([s[3] for s in self.stagger_rows], n_z),
            zdisk=np.tile(np.arange(n_z), len(self.stagger_rows)),
            stagger_um=np.concatenate([s[4] for s in self.stagger_rows])))
        n_tr = len(self.trace_rows)
        trace = pd.DataFrame(dict(
            t_s=np.repeat([s[0] for s in self.trace_rows], N),
            t_activation_s=np.repeat([s[1] for s in self.trace_rows], N),
            myofibril=np.full(n_tr * N, self.trace_row),
            sarcomere=np.tile(np.arange(1, N + 1), n_tr),
            sl_um=np.concatenate([s[2] for s in self.trace_rows]) if n_tr else np.zeros(0)))
        return dict(time_series=self.time_series(), stagger=stagger, sl_trace=trace,
                    sarcomeres=sarcomeres, myofibrils=myofibrils, **self.position_tables())

    def position_tables(self) -> dict[str, pd.DataFrame]:
        """Node positions per (sample, row, Z-disk) and each row's place in the cross-section;
        two empty tables unless positions are recorded (the file is then as without them)."""
        if self.position_rows is None:
            return dict(positions=pd.DataFrame(), cross_section=pd.DataFrame())
        lattice, samples = self.lattice, self.position_rows
        nrow, n_z = lattice.nrow, self.mesh.n_elem + 1
        per_sample = nrow * n_z
        positions = pd.DataFrame(dict(
            t_s=np.repeat([s[0] for s in samples], per_sample),
            phase=np.repeat([s[1] for s in samples], per_sample),
            t_activation_s=np.repeat([s[2] for s in samples], per_sample),
            row=np.tile(np.repeat(np.arange(nrow), n_z), len(samples)),
            zdisk=np.tile(np.arange(n_z), nrow * len(samples)),
            x_um=np.concatenate([s[3].ravel() for s in samples])))
        myofibril = np.full(nrow, -1)
        myofibril[lattice.myofibril_rows] = np.arange(1, lattice.n_myofibrils + 1)
        cross_section = pd.DataFrame(dict(
            row=np.arange(nrow), kind=np.where(myofibril > 0, "myofibril", "ecm"),
            myofibril=myofibril, y_um=lattice.y_um, z_um=lattice.z_um))
        return dict(positions=positions, cross_section=cross_section)
