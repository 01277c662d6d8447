"""Statistics and verdict rules shared by every study.

- :data:`ALPHA`: the significance level of every Welch test the studies judge on;
- :func:`welch`: Welch's unequal-variance t-test (the paper's "significantly");
- :func:`mean_sd`: mean and sample SD of a sample, NaN where undefined;
- :func:`condition_label`: the name of a desmin condition (``wt``, ``null``, ``0.1-ecm``);
- :func:`verdict`: one rule from a list of checks to a verdict on a finding or conjecture.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
from scipy.special import stdtr

from fiber.model.desmin import condition_label

__all__ = ["ALPHA", "NOT_JUDGED", "VERDICTS", "condition_label", "mean_sd", "verdict", "welch"]

ALPHA = 0.05

NOT_JUDGED = "not judged"
# the verdicts on a finding or conjecture, strongest first
VERDICTS = ("supported", "mixed", "not supported", NOT_JUDGED)


def welch(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Welch's t-test of two samples: ``(t, dof, two-sided p)``; NaN when undefined."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    na, nb = a.size, b.size
    if na < 2 or nb < 2:
        return math.nan, math.nan, math.nan
    va, vb = a.var(ddof=1) / na, b.var(ddof=1) / nb
    se2 = va + vb
    if se2 <= 0:
        return math.nan, math.nan, math.nan
    t = (a.mean() - b.mean()) / math.sqrt(se2)
    dof = se2 ** 2 / (va ** 2 / (na - 1) + vb ** 2 / (nb - 1))
    # scipy.stats.t.sf(|t|, dof) is stdtr(dof, -|t|); scipy.stats itself costs ~2 s to import,
    # paid by every Snakefile parse and job that imports this module
    return float(t), float(dof), float(2.0 * stdtr(dof, -abs(t)))


def mean_sd(x: Sequence[float]) -> tuple[float, float]:
    """``(mean, sample SD)`` of ``x``: the mean is NaN for an empty sample, the SD (ddof 1)
    for fewer than two values."""
    x = np.asarray(x, float)
    return (float(x.mean()) if x.size else math.nan,
            float(x.std(ddof=1)) if x.size > 1 else math.nan)


def verdict(checks: Iterable[bool]) -> str:
    """The verdict on a claim from its checks (each True where the claim holds):
    ``supported`` when every check holds, ``mixed`` when some do, ``not supported`` when none
    does, and ``not judged`` when there is no check at all: an empty list is evidence of
    nothing, never support."""
    checks = [bool(c) for c in checks]
    if not checks:
        return NOT_JUDGED
    if all(checks):
        return "supported"
    return "mixed" if any(checks) else "not supported"
