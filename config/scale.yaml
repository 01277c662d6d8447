# The scale study (fiber.studies.scale; docs/explanation/conjectures.md, results/scale.md): the paper's design on
# planar sheets and hexagonal bundles of growing size, judged against the Discussion's
# conjectures C1-C3 (S-1..S-3).
#   snakemake -j2 --configfile config/scale.yaml
# Merged over config/config.yaml: the same parameter set, protocols and integrator.
targets: [scale]
scale_study:
  enabled: true
  # planar 10 and hexagonal 61 have their centres equally far from the ECM (5 myofibrils):
  # the fair 2D-3D comparison of C1
  planar: [10, 20, 40]
  hexagonal: [19, 61, 127]
  n_sarcomeres: 200
  # seeds per condition (common random numbers across conditions); the whole design is ~17
  # core-hours (docs/how-to/slurm.md): a cluster run. config/scale_reduced.yaml is the part that
  # runs on a 2-core machine in about an hour.
  seeds: 10
  fractions: [0.01, 0.1, 0.5]
  placements: [ecm, random, central]
  # also exactly the fiber's ECM links (finding 12's condition)
  ecm_interfaces: true
  # the opt-in target scale_large (`snakemake -j2 --configfile config/scale.yaml
  # --config targets='[scale,scale_large]'`): wild type and null of a ~1 M-sarcomere bundle;
  # SLURM resources in workflow/profiles/slurm
  large:
    geometry: hexagonal
    n_myofibrils: 1000
    n_sarcomeres: 1000
    seeds: [1]
