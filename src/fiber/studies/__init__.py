"""Studies: batches of runs and what is made of them.

:mod:`fiber.studies.specs` describes one run as data and runs batches of them; each study is a
subpackage of the same shape (the study's config object, its analysis, its report):
:mod:`~fiber.studies.paper` (the reproduction of Meyer et al. 2010),
:mod:`~fiber.studies.scale`, :mod:`~fiber.studies.eccentric` and
:mod:`~fiber.studies.global_sensitivity`.
"""
