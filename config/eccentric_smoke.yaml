# Smoke test of the eccentric study: the same DAG on a tiny fiber with two short contractions.
#   snakemake -j2 --configfile config/eccentric_smoke.yaml      (~1 min)
targets: [eccentric]
reduced: "a 3 x 20 fiber, 2 seeds and two short contractions, to check that the study runs: its verdicts test nothing"
eccentric_study:
  enabled: true
  n_myofibrils: 3
  n_sarcomeres: 20
  seeds: 2
  protocol:
    n_contractions: 2
    isometric_s: 0.1
    hold_s: 0.05
    relax_s: 0.1
    strain: 0.2
    damage_fraction: 0.5
  strains: [0.1, 0.2]
  speeds_L_per_s: [1.0]
  fractions: [0.1, 0.5]
  placements: [ecm, random]
  damage_controls: [0.0]
