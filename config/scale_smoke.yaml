# Smoke test of the scale study: the same DAG on tiny fibers with a short activation.
#   snakemake -j2 --configfile config/scale_smoke.yaml      (~1 min)
targets: [scale, scale_large]
reduced: "fibers of 2 to 7 myofibrils x 12 sarcomeres, 2 seeds and a 0.3 s activation, to check that the study runs: its verdicts test nothing"
protocols:
  fixed_end:
    activation_duration_s: 0.3
scale_study:
  enabled: true
  planar: [2, 4]
  hexagonal: [7]
  n_sarcomeres: 12
  seeds: 2
  fractions: [0.1]
  placements: [ecm, random, central]
  ecm_interfaces: true
  large:
    geometry: hexagonal
    n_myofibrils: 19
    n_sarcomeres: 20
    seeds: [1]
