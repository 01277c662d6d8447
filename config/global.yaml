# Global sensitivity study (fiber.studies.global_sensitivity; docs/how-to/run-a-study.md, G-1):
#   snakemake -j2 --configfile config/global.yaml
# Merged over config/config.yaml: the same parameter set, 10 x 200 mesh and protocols.
targets: [global_sensitivity]
# The screening mesh: 5 x 100, the mesh check's 0.5x (same qualitative effects, finding 11). At
# the paper's 10 x 200 part of the factor space pops sarcomeres through the whole activation
# (such a point takes minutes, docs/explanation/evidence/global-screening.md); delete this block for 10 x 200 on a cluster.
model:
  n_myofibrils: 5
  n_sarcomeres: 100
global_sensitivity:
  enabled: true
  # every factor of G-1 (fiber.global_sensitivity.factors.NAMES), or a list
  factors: all
  # seeds per point (1..n), common to all points; each point runs 14 conditions per seed
  seeds: 2
  # Morris screening: trajectories x (factors + 1) points
  morris:
    trajectories: 4
    levels: 4
    seed: 1
  # Sobol indices (Saltelli, first and total order): base_samples x (factors + 2) points, on
  # the n_factors leading factors of the screening ("auto") or a list. 8 is a reduced count
  # for one machine; docs/explanation/evidence/global-screening.md sizes the full stage for a cluster.
  sobol:
    enabled: true
    base_samples: 8
    factors: auto
    n_factors: 6
    seed: 1
  # joint calibration: a set proposed by a surrogate fitted to all points and the `candidates`
  # sampled sets with plausible readings that pass the most findings, each simulated with this
  # many seeds beside the default set (fiber.global_sensitivity.calibration)
  calibration:
    enabled: true
    seeds: 10
    seed: 1
    candidates: 3
