# The scale study reduced to what a 2-core machine runs in about an hour: fibers up to 20
# planar and 61 hexagonal myofibrils, 3 seeds. Planar 4 / hexagonal 7 and planar 10 /
# hexagonal 61 are the pairs at equal distance of the centre from the ECM (2 and 5).
#   snakemake -j2 --configfile config/scale.yaml config/scale_reduced.yaml
scale_study:
  enabled: true
  planar: [4, 10, 20]
  hexagonal: [7, 19, 61]
  n_sarcomeres: 200
  seeds: 3
  fractions: [0.01, 0.1, 0.5]
  placements: [ecm, random, central]
  ecm_interfaces: true
