# The scale study at 3 seeds instead of 10: every fiber of config/scale.yaml, plus planar 4 and
# hexagonal 7, the pair whose centres are 2 myofibrils from the ECM (planar 10 and hexagonal
# 61 are the pair at 5). About 45 minutes on 2 cores (docs/how-to/run-a-study.md).
#   snakemake -j2 --configfile config/scale.yaml config/scale_reduced.yaml
reduced: "3 seeds per condition instead of 10"
scale_study:
  enabled: true
  planar: [4, 10, 20, 40]
  hexagonal: [7, 19, 61, 127]
  n_sarcomeres: 200
  seeds: 3
  fractions: [0.01, 0.1, 0.5]
  placements: [ecm, random, central]
  ecm_interfaces: true
