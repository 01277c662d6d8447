"""Global sensitivity of the findings to every constant (SALib): factors, points, analysis, report.

- :mod:`.factors`: the problem spec, which constants vary over which ranges (G-1);
- :mod:`.evaluate`: one sample point, its runs, outputs and finding verdicts;
- :mod:`.study`: :class:`GlobalStudy`, the design object (problem spec, sample, points and
  their files) the workflow and a notebook share;
- :mod:`.analysis`: the points collected and analysed with SALib (Morris, Sobol);
- :mod:`.report`: the figures and ``results/global_sensitivity.md``.
"""

from fiber.studies.global_sensitivity.evaluate import FINDINGS, OUTPUTS, PointResult, evaluate_point
from fiber.studies.global_sensitivity.factors import FACTORS, Factor
from fiber.studies.global_sensitivity.study import STAGES, GlobalStudy, Point

__all__ = ["FACTORS", "FINDINGS", "OUTPUTS", "STAGES", "Factor", "GlobalStudy", "Point", "PointResult",
           "evaluate_point"]
