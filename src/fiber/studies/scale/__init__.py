"""The scale study: the paper's findings against fiber size and geometry (Discussion, C1-C3).

:class:`ScaleStudy` (the design: which fibers, conditions, seeds and files), :mod:`.analysis`
(per-fiber statistics and the verdicts on the Discussion's three conjectures) and
:mod:`.report` (figures and ``results/scale.md``).
"""

from fiber.studies.scale.study import ScaleStudy

__all__ = ["ScaleStudy"]
