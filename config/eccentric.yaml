# The eccentric study (fiber.studies.eccentric; docs/explanation/injury.md, results/eccentric.md): repeated
# lengthening contractions of wild type, null and the Fig 7 partial contents, judged against
# Sam et al. 2000 (null less injured) and Palmisano et al. (injury rising with desmin content
# and saturating), under two injury readings (E-1, E-2).
#   snakemake -j2 --configfile config/eccentric.yaml
# Merged over config/config.yaml: the same parameter set and integrator.
targets: [eccentric]
eccentric_study:
  enabled: true
  # 5 x 100, as the global study's screening (G-5, E-3): 400 runs in ~25 min
  # here. A wild-type run at the paper's 10 x 200 costs 66 s (popping sarcomeres set the step
  # size), ~9x more: set 10 and 200 for the paper's mesh on a cluster (about 5 core-hours)
  n_myofibrils: 5
  n_sarcomeres: 100
  seeds: 10
  # fiber.protocols.Eccentric fields (M-20); strain and speed here are those of
  # the content and control series
  protocol:
    sl_activation_um: 2.45
    n_contractions: 10
    strain: 0.1
    speed_L_per_s: 1.0
    damage_fraction: 0.5
  strains: [0.1, 0.2, 0.3]
  speeds_L_per_s: [0.5, 1.0, 2.0]
  fractions: [0.01, 0.05, 0.1, 0.25, 0.5, 0.9]
  placements: [ecm, random, central]
  # wild type and null under other damage fractions: 0 is the law off
  damage_controls: [0.0, 0.2]
