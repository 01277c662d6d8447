# Config checks, the study design and the job specs.
#
# fiber.studies.paper.design.Design turns the config into every run (result path, RunSpec, batch). One
# simulation job makes one batch (all seeds of one condition) in one process. Its params hold
# the plain-dict RunSpec of each run, with only the parameters the run depends on
# (fiber.model.params.relevant_fields), so editing a parameter in the config reruns exactly the
# batches that use it.

import re
import shlex
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

import fiber
import fiber.numerics.warmup
import fiber.provenance
import fiber.studies.config
import fiber.studies.global_sensitivity.calibration
from fiber.model.params import FIG2_FIELDS
from fiber.studies.paper.design import DesignError

RUNS_DIR = fiber.studies.config.RUNS_DIR
TABLES_DIR = "results/tables"
FIGURES_DIR = "results/figures"
LOGS_DIR = "results/logs"
BENCH_DIR = "results/benchmarks"
# Written by rule compile_kernels once the kernels of this simulation code are compiled; every
# simulation job waits for it (ancient: only the order matters, the code is in their params).
KERNELS_READY = f"results/kernels/{fiber.provenance.source_fingerprint()}.ready"


def script_code(script):
    """A job's code param: the fingerprint of its script and of the package code it imports
    (fiber.provenance), so that an edit reruns exactly the jobs whose code it changes.
    """
    return fiber.provenance.script_fingerprint(
        Path(workflow.basedir) / "scripts" / script
    )


def config_error(key, message):
    raise WorkflowError(f"Invalid config: '{key}': {message}")


# ---------------------------------------------------------------- config checks
# every study object, the targets and the figure colours (fiber.studies.config)
try:
    CHECKED = fiber.studies.config.check_config(config)
except DesignError as exc:
    config_error(exc.key, str(exc).split(": ", 1)[1])
DESIGN = CHECKED.design
TARGETS = list(CHECKED.targets)
GLOBAL = CHECKED.global_study
SCALE = CHECKED.scale
ECCENTRIC = CHECKED.eccentric
GLOBAL_DIR = fiber.studies.config.GLOBAL_DIR
SCALE_DIR = fiber.studies.config.SCALE_DIR
ECC_DIR = fiber.studies.config.ECCENTRIC_DIR

BASE = DESIGN.base
FIXED_END = DESIGN.fixed_end
FRACTIONS = DESIGN.fractions
DESMIN_PLACEMENTS = DESIGN.placements
SENS_PARAMETERS = DESIGN.sensitivity_parameters
LENGTH_TENSION_POINTS = DESIGN.length_tension_points
MESH_SCALES = DESIGN.mesh_scales

FIGURES = config["figures"]


def style(name):
    """Style of one figure: the common block updated by the figure's own block."""
    return {**(FIGURES.get("common") or {}), **(FIGURES.get(name) or {})}


# ---------------------------------------------------------------- runs and batches
def runs(*studies):
    return DESIGN.paths(*studies)


def labels(*studies):
    return DESIGN.labels(*studies)


def sensitivity_baseline():
    return DESIGN.sensitivity_baseline()


def _batch_paths(study, keys, **wildcards):
    """The run files of one batch job: every seed, and every value of a key given as a list
    (e.g. both Table 1 directions); string keys may be wildcard patterns."""
    paths = [[]]
    for key in keys:
        values = key if isinstance(key, (list, tuple)) else [key]
        values = [str(v).format(**wildcards) if wildcards else str(v) for v in values]
        paths = [p + [v] for p in paths for v in values]
    return [
        DESIGN.path(study, *p, seed=s, reuse=False)
        for p in paths
        for s in DESIGN.seeds[study]
    ]


def batch_outputs(study, *keys):
    """Output patterns of one batch job, other keys left as wildcards (fiber.studies.paper.design: a batch is
    all seeds of one condition, of one desmin fraction or of one Table 1 parameter)."""
    return _batch_paths(study, keys)


def batch_specs(study, *keys):
    """params function: the plain-dict RunSpec of every output of a batch job, in output order.

    It takes only the wildcards (Snakemake compares params of functions of the wildcards for
    its rerun trigger), so it rebuilds the output paths from the same patterns."""

    def specs(wildcards):
        return [
            DESIGN.spec(p).to_dict() for p in _batch_paths(study, keys, **wildcards)
        ]

    return specs


def one_of(values):
    """A wildcard constraint matching exactly ``values`` (none: matching nothing)."""
    return "|".join(re.escape(str(v)) for v in values) or "(?!)"


def length_tension_priority(wildcards):
    """Scheduling priority of a length-tension job: the further down the descending limb, the
    longer it runs (10 seeds, wild type: ~50 s at 3.6 um, ~40 s at 3.4 um, ~10 s at 3.2 um, ~3 s
    on the ascending limb; the null about half): 3.6 um wild type 25, 3.4 um 23, 3.6 um null
    22, ..., so the longest start first and the jobs left for the end are short ones."""
    beyond = float(wildcards.sl) - DESIGN.fixed_end.sl_activation_um
    return 10 + 2 * max(0, round(10 * beyond)) + 3 * (wildcards.condition == "wt")


def fig2_model():
    """Only the Params fields Fig 2 draws from."""
    return {k: getattr(BASE, k) for k in FIG2_FIELDS}


def table_outputs(*names):
    return [f"{TABLES_DIR}/{n}.{ext}" for n in names for ext in ("csv", "parquet")]


# Tables the validation report reads (fiber.studies.paper.validation).
def validation_tables():
    names = [
        "fixed_end_stress",
        "passive_stagger_stats",
        "passive_zdisk_stats",
        "fixed_end_zdisk_stats",
        "fixed_end_stagger_stats",
        "fixed_end_sarcomeres",
    ]
    if FRACTIONS and DESMIN_PLACEMENTS:
        names.append("desmin_summary")
    if SENS_PARAMETERS:
        names.append("sensitivity")
    if LENGTH_TENSION_POINTS:
        names.append("length_tension_stats")
    if MESH_SCALES:
        names.append("mesh_check")
    return {n: f"{TABLES_DIR}/{n}.parquet" for n in names}


# The sparse solvers' kernels (half the compile) only when a run needs them: the scale study's
# fibers, or a design mesh beyond the band's rows (fiber.numerics.warmup.needs_sparse). A global or
# eccentric point that needs them compiles them itself.
SPARSE_KERNELS = SCALE.enabled or fiber.numerics.warmup.needs_sparse(
    run.spec.params_obj() for run in DESIGN.runs.values()
)


# ---------------------------------------------------------------- scale study (rules/scale.smk)
def scale_outputs(large):
    seeds = SCALE.large_seeds if large else SCALE.seeds
    return [
        f"{SCALE_DIR}/runs/{{fiber}}/{{protocol}}/{{label}}/seed{s}.parquet"
        for s in seeds
    ]


def scale_specs(large):
    """params function: the plain-dict RunSpec of every output of a batch, in output order."""

    def specs(wildcards):
        key = f"{wildcards.fiber}/{wildcards.protocol}/{wildcards.label}"
        return [spec.to_dict() for _, spec in SCALE.batches(large)[key]]

    return specs


def scale_table_outputs(*names):
    return {
        f"{n}_{ext}": f"{SCALE_DIR}/tables/{n}.{ext}"
        for n in names
        for ext in ("csv", "parquet")
    }


def scale_report_input():
    out = {
        k: v
        for k, v in scale_table_outputs(
            "scale_fibers", "scale_attenuation", "scale_verdicts"
        ).items()
        if k.endswith("parquet")
    }
    section = SCALE.section_runs()
    if section:
        out["section_wt"], out["section_null"] = section
        out["animation"] = f"{SCALE_DIR}/figures/scale_animation.gif"
    if "scale_large" in TARGETS:
        out["large"] = f"{SCALE_DIR}/tables/scale_large.parquet"
    return out


def scale_figures():
    """The figures of the page; the cross-section map only if the design has a bundle."""
    names = ["scale_size", "scale_attenuation"]
    if SCALE.section_runs():
        names.append("scale_section")
    return {
        f"{f}_{ext}": f"{SCALE_DIR}/figures/{f}.{ext}"
        for f in names
        for ext in ("png", "pdf")
    }


# ---------------------------------------------------------------- eccentric study (rules/eccentric.smk)
def eccentric_outputs():
    return [
        f"{ECC_DIR}/runs/{{fiber}}/{{case}}/{{label}}/seed{s}.parquet"
        for s in ECCENTRIC.seeds
    ]


def eccentric_specs(wildcards):
    """params function: the plain-dict RunSpec of every output of a batch, in output order."""
    key = f"{wildcards.case}/{wildcards.label}"
    return [spec.to_dict() for _, spec in ECCENTRIC.batches()[key]]


def eccentric_table_outputs(*names):
    return {
        f"{n}_{ext}": f"{ECC_DIR}/tables/{n}.{ext}"
        for n in names
        for ext in ("csv", "parquet")
    }


ECC_TABLES = (
    "eccentric_runs",
    "eccentric_contractions",
    "eccentric_conditions",
    "eccentric_tests",
    "eccentric_verdicts",
    "eccentric_stretch_sl",
)
ECC_FIGURES = (
    "eccentric_contractions",
    "eccentric_content",
    "eccentric_grid",
    "eccentric_mechanism",
)


def eccentric_figures():
    return {
        f"{f}_{ext}": f"{ECC_DIR}/figures/{f}.{ext}"
        for f in ECC_FIGURES
        for ext in ("png", "pdf")
    }
