# The global study on the paper's 10 x 200 mesh instead of the screening mesh (5 x 100) of
# config/global.yaml. Merged over both (docs/how-to/run-a-study.md):
#   snakemake -j2 --configfile config/global.yaml config/global_paper_mesh.yaml -- \
#       results/global/morris.csv results/global/default_points.csv    # the screening alone
# The screening takes 45-52 minutes here (2 cores): over a quarter of its points pop sarcomeres
# or move fast at 3 um and take minutes each (docs/explanation/evidence/global-screening.md says why). The
# Sobol stage and the calibration at this mesh are a cluster run (workflow/profiles/slurm). The
# results replace those of the 5 x 100 mesh in results/global/ (every point reruns on the change
# of mesh).
model:
  n_myofibrils: 10
  n_sarcomeres: 200
