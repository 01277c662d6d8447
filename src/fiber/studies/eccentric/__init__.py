"""The lengthening-contraction study: wild type, null and partial desmin under repeated
eccentric contractions, judged against Sam et al. (2000) and Palmisano et al. (E-1, E-2).

- :mod:`.study`: the design object (conditions x seeds, each run's file and spec);
- :mod:`.analysis`: per-run outcomes, condition statistics, Welch tests and verdicts;
- :mod:`.report`: the figures and ``results/eccentric.md``.
"""

from fiber.studies.eccentric.study import EccentricStudy

__all__ = ["EccentricStudy"]
