"""The paper's design under its first name: ``from fiber.design import Design`` keeps working.

The design lives in :mod:`fiber.studies.paper.design`.
"""

from fiber.studies.paper.design import *  # noqa: F401,F403
