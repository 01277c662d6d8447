# Snakemake 9 workflow profile for snakemake-executor-plugin-slurm (>= 2.x;
# option names checked against 2.8.0 with snakemake 9.27).
#
#   pip install ".[slurm]"
#   snakemake --workflow-profile workflow/profiles/slurm -j 50            # full design
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/smoke.yaml
#
# Every key is a snakemake command-line option without the leading "--"; options
# given on the command line replace the value here (a list such as
# group-components is replaced as a whole). A workflow profile replaces
# workflow/profiles/default, so the settings of that profile that matter on a
# cluster as well are repeated below.
#
# The values work on a cluster WITHOUT an accounting database (no slurmdbd),
# such as the throw-away test cluster of tests/slurm/cluster.sh, and equally on
# one with accounting (squeue answers on both). Sites usually only need to set
# slurm_partition (and slurm_account where accounting exists) below.
# Needs the SLURM client commands (sbatch, squeue, scontrol, srun) on PATH and
# SLURM_CONF pointing at the cluster's slurm.conf if it is not in /etc/slurm.

executor: slurm

# At most this many SLURM jobs queued/running at once (with the grouping below
# the full design's 25 simulation batches go out as 9 SLURM jobs, plus the compile
# job, the report and the aggregates and figures as they become ready).
jobs: 50

# Seconds to wait for output files to appear after a job finished (shared
# file systems can lag). Only costs time when an output is really missing.
latency-wait: 30

printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# Same rerun triggers as the default (local) profile, so a config edit reruns the
# same jobs on a cluster as on a laptop.
rerun-triggers: [mtime, params, input, code]

# ---- resources ------------------------------------------------------------
# runtime is in minutes (sbatch -t), mem_mb is per SLURM job (sbatch --mem);
# CPUs come from each rule's threads (1 for every rule of this workflow).
default-resources:
  mem_mb: 1000
  runtime: 10
  # slurm_partition: debug    # set your site's partition; without it SLURM uses
  #                           # the cluster's Default=YES partition.
  # slurm_account: myproject  # only on clusters WITH accounting (slurmdbd):
  #                           # without it sbatch -A fails.

# Sized from the benchmark: files of a full run (config/config.yaml, 10 x 200
# mesh, results/benchmarks/<rule>/...tsv) on a 2-core machine running two jobs
# at once. A simulation job is a batch run in one process: all seeds of one
# condition (10 runs in the full design; 30 for a desmin fraction, 40 for the
# length-tension points short of the fixed-end SL, 170 for a Table 1 direction,
# ~35 s here); a job peaks at max_rss ~340 MB
# (numba, numpy, pyarrow dominate; the mesh itself is small, and a batch holds
# one run at a time) and a run takes 0.1-0.3 s at 3 um, 1-5 s activated beyond 3 um;
# the aggregates peaked at 250-330 MB and 3-17 s. Memory is about 3x the peak,
# runtime several times the longest batch: exceeding either kills the job,
# while a generous request costs little for such short jobs. Larger meshes
# (mesh_check scale 2, or a bigger model.n_sarcomeres) need more of both, hence
# simulate_mesh's larger values; raise them when you grow the model.
set-resources:
  simulate_passive:
    mem_mb: 1000
    runtime: 10
  simulate_fixed_end:
    mem_mb: 1000
    runtime: 10
  simulate_desmin:
    mem_mb: 1000
    runtime: 10
  simulate_desmin_interface:
    mem_mb: 1000
    runtime: 10
  simulate_sensitivity:
    mem_mb: 1000
    runtime: 10
  simulate_length_tension:
    mem_mb: 1000
    runtime: 60
  simulate_length_tension_short:
    mem_mb: 1000
    runtime: 10
  simulate_mesh:
    mem_mb: 2000
    runtime: 30
  aggregate_passive:
    mem_mb: 1000
    runtime: 5
  aggregate_fixed_end:
    mem_mb: 1000
    runtime: 5
  aggregate_stress:
    mem_mb: 1000
    runtime: 5
  aggregate_sensitivity:
    mem_mb: 1000
    runtime: 5
  aggregate_length_tension:
    mem_mb: 1000
    runtime: 5
  aggregate_mesh:
    mem_mb: 1000
    runtime: 5
  # global study (config/global.yaml): one point is 28 runs; on the 5 x 100 screening mesh
  # 2-140 s here, at 10 x 200 7-105 s for most points but ~30 min where sarcomeres pop
  # through the whole activation (docs/explanation/evidence/global-screening.md): the runtime covers that tail
  global_point:
    mem_mb: 1000
    runtime: 60
  global_point_sobol:
    mem_mb: 1000
    runtime: 60
  global_calibration:
    mem_mb: 2000
    runtime: 30
  global_screening:
    mem_mb: 1000
    runtime: 5
  global_sobol:
    mem_mb: 1000
    runtime: 5
  # scale study (config/scale.yaml): a batch is all seeds of one fiber and condition; here a
  # 61-myofibril bundle's partial-desmin run took ~1-2 min and a 127-bundle's ~2-5 min, so
  # a batch of 10 seeds fits in 60 min
  scale_simulate:
    mem_mb: 2000
    runtime: 60
  # the ~1 M-sarcomere bundle (scale_large): one run per job, ~1 GB measured, hours of CPU
  scale_simulate_large:
    mem_mb: 8000
    runtime: 480
  scale_tables:
    mem_mb: 2000
    runtime: 10
  scale_large_tables:
    mem_mb: 2000
    runtime: 10
  # eccentric study (config/eccentric.yaml): a batch is all 10 seeds of one condition; a
  # 10-contraction run took 4-15 s at 5 x 100 here and ~60 s at 10 x 200 (30 % strain at
  # 0.5 L/s is the longest), so a 10 x 200 batch fits in 60 min
  eccentric_simulate:
    mem_mb: 1000
    runtime: 60
  eccentric_tables:
    mem_mb: 2000
    runtime: 10

# ---- grouping of short jobs -------------------------------------------------
# Every simulation job is a batch of seconds to a minute (25 batches of 722
# runs in the full design), and the 14 aggregate and figure jobs are short. One
# SLURM job each would still queue many tiny jobs whose start-up (snakemake
# parses the workflow in every job) costs as much as the work. So:
#   - "sim": all simulation rules form one group; group-components bundles 3
#     independent batches into one SLURM job (16 SLURM jobs for the full
#     design, each a few minutes long; 5 for the 13 batches of
#     config/smoke.yaml);
#   - "post": all aggregates and figures run together in one SLURM job once the
#     runs they need exist.
# The global study (config/global.yaml) adds its Morris points to "sim", its Sobol points to
# "sobol" (they wait for the screening, which is a SLURM job of its own) and its analyses and
# page to "post".
# compile_kernels is in no group: it runs once, first, as a SLURM job of its own (default
# resources; ~30 s and ~390 MB), and every simulation waits for it. In a group it would join
# all simulations into one connected component, hence one SLURM job.
# cores: 1 makes each group job a single-CPU job that runs its members one after
# the other (snakemake stacks group members in series up to --cores, and sums
# their runtime): small jobs like that fit into any gap of a busy cluster, and
# the many group jobs still run side by side. Raise cores (e.g. to 4) to run
# members of a group in parallel inside one bigger allocation; memory is then
# summed over the members running at once. Results do not depend on grouping:
# each run is seeded by its spec alone.
cores: 1
groups:
  - simulate_passive=sim
  - simulate_fixed_end=sim
  - simulate_desmin=sim
  - simulate_desmin_interface=sim
  - simulate_sensitivity=sim
  - simulate_length_tension=sim
  - simulate_length_tension_short=sim
  - simulate_mesh=sim
  - global_point=sim
  - global_point_sobol=sobol
  - aggregate_passive=post
  - aggregate_fixed_end=post
  - aggregate_stress=post
  - aggregate_sensitivity=post
  - aggregate_length_tension=post
  - aggregate_mesh=post
  - fig2=post
  - fig3=post
  - fig4=post
  - fig5=post
  - fig6=post
  - fig7=post
  - fig_length_tension=post
  - global_default=post
  - global_sobol=post
  - global_calibration=post
  - global_report=post
  - scale_simulate=sim
  - scale_tables=post
  - scale_large_tables=post
  - scale_report=post
  - eccentric_simulate=sim
  - eccentric_tables=post
  - eccentric_report=post
group-components:
  - sim=3
  - post=20
  - sobol=3
# (Alternative without groups: slurm-array-jobs: all submits each rule's ready
# jobs as one SLURM job array; every run is then still its own array task.)

# ---- job status polling -------------------------------------------------
# The plugin's default status command is sacct whenever sacct is on PATH.
# Without slurmdbd sacct only answers "accounting storage is disabled" and
# the plugin then waits forever without an error. squeue works on every
# cluster as long as finished jobs stay visible in slurmctld for MinJobAge
# seconds (SLURM default 300; cluster.sh keeps it); the plugin accepts squeue
# only if MinJobAge >= 3 * slurm-init-seconds-before-status-checks (otherwise it
# silently falls back to sacct).
slurm-status-command: squeue
# First status check after submission (plugin default: 40 s, which makes even
# a tiny workflow take ~45 s). After each round that saw a job finish the
# plugin polls again after this many seconds; rounds with no finished job
# add 10 s each (capped at 180 s), so a long run does not hammer slurmctld.
slurm-init-seconds-before-status-checks: 2
# Generic snakemake poll interval, used until the plugin's first status round
# (default 10 s).
seconds-between-status-checks: 2
# No account flag for sbatch (2.8.0 also proceeds without one when it cannot
# guess an account via sacct).
slurm-no-account: true
# Keep SLURM's per-job logs (.snakemake/slurm_logs/) also for successful jobs
# when debugging:
# slurm-keep-successful-logs: true

# ---- clusters WITH accounting (slurmdbd) ----------------------------------
# squeue above works there too. To use sacct instead (also sees jobs older than
# MinJobAge, and enables efficiency reports), replace the polling block with:
# slurm-status-command: sacct
# slurm-init-seconds-before-status-checks: 40
# slurm-efficiency-report: true
# and set slurm_account under default-resources (dropping slurm-no-account).
