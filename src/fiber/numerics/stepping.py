"""A protocol's phases stepped through an integrator, sample by sample.

:func:`fiber.simulate` records every sample this yields; :mod:`fiber.numerics.warmup` only drives the
kernels. The module imports neither pandas nor pyarrow, so a process that only compiles the
kernels stays small.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from fiber.model.protocols import Phase
from fiber.numerics.solvers import Integrator


def step_phases(plan: list[Phase], solver: Integrator, x: np.ndarray, lce: np.ndarray,
                grips: np.ndarray, before_phase: Callable[[Phase], None] | None = None,
                at_phase_start: Callable[[Phase, float, np.ndarray], None] | None = None,
                ) -> Iterator[tuple[Phase, int, float, float, np.ndarray, np.ndarray, np.ndarray]]:
    """Run ``plan`` from time 0 and yield ``(phase, k, t_s, t_phase_s, x, lce, v)`` at each of
    its sample times (the integrator's dense output there; the last sample of a phase is its
    end, reached exactly). ``before_phase(phase)`` runs before the integrator starts a phase,
    ``at_phase_start(phase, t_s, x)`` right after. The final state is the solver's."""
    t = 0.0
    t_on = t_off = None  # stimulation onset and end of the current contraction
    for phase in plan:
        t_phase = t
        if phase.stimulation == "start":
            t_on, t_off = t, None
        elif phase.stimulation == "end":
            t_off = t
        elif phase.stimulation == "off":
            t_on = t_off = None
        if before_phase is not None:
            before_phase(phase)
        solver.start_phase(t, x, lce, grips, phase.grip_velocity_um_per_s, t_on, t_off)
        if at_phase_start is not None:
            at_phase_start(phase, t, x)
        last = len(phase.sample_times_s) - 1
        for k, ts in enumerate(phase.sample_times_s):
            t_sample = t_phase + ts
            if k == last:
                solver.advance_to(t_sample)  # phase ends exactly
            else:
                solver.advance_past(t_sample)
            yield (phase, k, t_sample, ts, *solver.sample(t_sample))
        t, x, lce, grips = solver.t, solver.x, solver.lce, solver.grips_at(solver.t)
