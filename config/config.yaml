# Full reproduction of Meyer et al. (2010), Biophys J 98:258 (10 x 200 mesh).
# Validated against workflow/schemas/config.schema.yaml before any job starts.

# What `snakemake` builds: the paper's reproduction; config/global.yaml switches to the
# global sensitivity study (global_sensitivity block below, off here).
targets: [reproduction]

# Integrator passed to fiber.simulate ("default", "paper", ...).
integrator: default

# Overrides of fiber.Params fields (units in the names); empty = the paper's values.
# Example: desmin_modulus_MPa: 10.0
model: {}

# Protocol fields (fiber.PassiveStretch / fiber.FixedEnd); unset fields keep their defaults.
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

# Seeds are 1..n; every study uses the first n of the same seeds (common random numbers).
passive:
  seeds: 10
fixed_end:
  seeds: 10

# Fig 7: partial desmin; wild type and null of the fixed-end study are the 100 % and 0 % ends.
desmin_study:
  enabled: true
  fractions: [0.01, 0.05, 0.1, 0.25, 0.5, 0.9]
  placements: [random, ecm, central]
  # and exactly the links of the two ECM interfaces (2/11 of all at 10 myofibrils; finding 12)
  ecm_interfaces: true
  seeds: 10

# Table 1: each parameter +/- change; "all" or a list of fiber.sensitivity.NAMES.
# 10 seeds x 17 x 2 = 340 runs, paired with the wild-type runs of the same seeds.
sensitivity:
  enabled: true
  parameters: all
  change: 0.1
  seeds: 10

# Fixed-end stress vs mean SL at activation (Discussion: no WT/null gap on the plateau,
# the descending limb the paper activates on, and beyond it). The point equal to
# protocols.fixed_end.sl_activation_um reuses the fixed-end runs. Activated beyond 3 um
# sarcomeres pop one after another and a run takes 5-45 s instead of 0.4 s
# (docs/explanation/evidence/descending-limb.md):
# 3.4 and 3.6 um are two thirds of the full run's time.
length_tension:
  enabled: true
  sl_activation_um: [2.2, 2.4, 2.6, 2.8, 3.0, 3.2, 3.4, 3.6]
  seeds: 10

# Mesh-size check: myofibrils and sarcomeres both scaled (0.5 -> 5 x 100, 2 -> 20 x 400).
mesh_check:
  enabled: true
  scales: [0.5, 2.0]
  seeds: 3

# Figure style. "common" applies to every figure; a figure's own block overrides it and
# changing it redraws only that figure.
figures:
  common:
    dpi: 200
    font_size: 9
    width_in: 3.5
    height_in: 2.8
    wt_color: "#000000"
    null_color: "#7f7f7f"
  fig2: {}
  fig3:
    seed: 1
  fig4:
    zdisk_step: 10
  fig5:
    seed: 1
  fig6:
    zdisk_step: 10
  fig7:
    colors: {random: "#1f4fd1", ecm: "#d62728", central: "#000000", nearest_ecm: "#ff7f0e"}
  length_tension: {}

# Global sensitivity study (fiber.global_sensitivity); settings in config/global.yaml.
global_sensitivity:
  enabled: false
