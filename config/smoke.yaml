# Smoke test: the same DAG as config/config.yaml on a tiny mesh with short activations.
#   snakemake -j2 --configfile config/smoke.yaml      (< 2 min)
integrator: default
reduced: "a 4 x 20 mesh, 2 seeds and a 0.3 s activation, to check that the workflow runs: its verdicts test nothing"
model:
  n_myofibrils: 4
  n_sarcomeres: 20
protocols:
  passive:
    sl_start_um: 2.2
    sl_end_um: 5.0
    grip_speed_mm_per_s: 0.085
    stretch_sample_strain: 0.05
  fixed_end:
    sl_start_um: 2.2
    sl_activation_um: 3.0
    activation_duration_s: 0.3
    grip_speed_mm_per_s: 0.085
    sample_interval_s: 0.01
    stagger_interval_s: 0.1
passive:
  seeds: 2
fixed_end:
  seeds: 2
desmin_study:
  enabled: true
  fractions: [0.1, 0.5]
  placements: [random, ecm, central]
  seeds: 2
sensitivity:
  enabled: true
  parameters: [n_myofibrils, desmin_modulus_MPa]
  change: 0.1
  seeds: 2
length_tension:
  enabled: true
  sl_activation_um: [2.4, 3.0]
  seeds: 2
mesh_check:
  enabled: true
  scales: [0.5]
  seeds: 2
figures:
  common:
    dpi: 100
    font_size: 9
    width_in: 3.5
    height_in: 2.8
    wt_color: "#000000"
    null_color: "#7f7f7f"
  fig2: {}
  fig3:
    seed: 1
  fig4:
    zdisk_step: 2
  fig5:
    seed: 1
  fig6:
    zdisk_step: 2
  fig7:
    colors: {random: "#1f4fd1", ecm: "#d62728", central: "#000000"}
  length_tension: {}
