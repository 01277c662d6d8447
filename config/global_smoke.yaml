# Smoke test of the global sensitivity study: the same DAG on a 4 x 20 mesh, 4 factors.
#   snakemake -j2 --configfile config/global_smoke.yaml      (~2 min)
targets: [global_sensitivity]
reduced: "a 4 x 20 mesh, 4 factors and a handful of points, to check that the study runs: its rankings and verdicts test nothing"
model:
  n_myofibrils: 4
  n_sarcomeres: 20
protocols:
  fixed_end:
    activation_duration_s: 0.3
global_sensitivity:
  enabled: true
  factors: [desmin_spring_nN_per_um, ecm_modulus_at_3um_MPa, placement_sd_links, ecm_model]
  seeds: 2
  morris:
    trajectories: 2
    levels: 4
    seed: 1
  sobol:
    enabled: true
    base_samples: 2
    factors: auto
    n_factors: 2
    seed: 1
  calibration:
    enabled: true
    seeds: 2
