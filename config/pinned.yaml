# The findings the full design reproduces today, at a fraction of its cost (tests/test_workflow.py
# pins their verdicts): the paper's 10 x 200 mesh and protocols, fewer seeds, only the desmin
# fraction and the sensitivity / length-tension / mesh points those findings read.
#   snakemake results/tables/validation.csv -j2 --configfile config/pinned.yaml   (~2 min)
# (the target first: --configfile takes every name after it)
# Pinned: 1 [myofibril force], 4 [total force], 5a, 5c, 6a, 7a, 7b, 8, 9a-9d, 10, 11.
integrator: default
reduced: "3 seeds, one per Table 1 parameter, and only the runs the pinned findings read: the other findings are not run"
model: {}
protocols:
  passive:
    sl_start_um: 2.2
    sl_end_um: 5.0
    grip_speed_mm_per_s: 0.085
    stretch_sample_strain: 0.05
  fixed_end:
    sl_start_um: 2.2
    sl_activation_um: 3.0
    activation_duration_s: 2.5
    grip_speed_mm_per_s: 0.085
    sample_interval_s: 0.01
    stagger_interval_s: 0.1
# 3 seeds keep every passive SL point (5a) and fixed-end time point (8) significant
# (largest Welch p 0.009 with 3 seeds; 2 seeds are not enough)
passive:
  seeds: 3
fixed_end:
  seeds: 3
# finding 4: 90 % desmin at the ECM and random is not different from wild type
desmin_study:
  enabled: true
  fractions: [0.9]
  placements: [random, ecm]
  seeds: 3
# findings 9a-9d need every parameter; one seed (paired with the wild-type run of seed 1)
sensitivity:
  enabled: true
  parameters: all
  change: 0.1
  seeds: 1
# finding 10 reads the points <= 2.45 um
length_tension:
  enabled: true
  sl_activation_um: [2.2, 2.4]
  seeds: 2
# finding 11 at 0.5x (5 x 100) and 2x (20 x 400, 2-5 s a run), one seed each
mesh_check:
  enabled: true
  scales: [0.5, 2.0]
  seeds: 1
figures:
  common:
    dpi: 100
  fig2: {}
  fig3:
    seed: 1
  fig4:
    zdisk_step: 10
  fig5:
    seed: 1
  fig6:
    zdisk_step: 10
  fig7: {}
  length_tension: {}
