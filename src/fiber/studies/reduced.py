"""A results page made from a reduced configuration says so under its title.

A configuration that cuts the design its study was made for (a smoke test's tiny mesh and
short activation, fewer seeds, a subset of the runs) names what it cuts in its top-level key
``reduced`` (``config/smoke.yaml``: "a 4 x 20 mesh, 2 seeds and a 0.3 s activation ...").
Each page the workflow writes passes through :func:`with_notice`, so a reader of a smoke run's
``results/validation.md`` learns before its first verdict that the verdicts test nothing.
"""

from __future__ import annotations

CONFIG_KEY = "reduced"


def notice(reduced: str | None) -> str:
    """The Markdown note for a page made under ``reduced`` (the config's value), or ``""``."""
    if not reduced:
        return ""
    return (f"> **Made from a reduced configuration:** {reduced.strip().rstrip('.')}. Its numbers "
            "are not the full configuration's (config key `reduced`).\n")


def with_notice(page: str, reduced: str | None) -> str:
    """``page`` (Markdown) with :func:`notice` under its ``# title``, or at its top without one."""
    note = notice(reduced)
    if not note:
        return page
    title, sep, rest = page.partition("\n")
    if title.startswith("# ") and sep:
        return f"{title}\n\n{note}{'' if rest.startswith(chr(10)) else chr(10)}{rest}"
    return f"{note}\n{page}"
