# Config checks and the run registry: which simulations exist, their paths and specs.
#
# Every simulation job's params is the plain-dict RunSpec of fiber.study, holding only the
# parameters the run depends on (fiber.params.relevant_fields), so editing a parameter in
# the config reruns exactly the jobs that use it.

from matplotlib.colors import is_color_like
from snakemake.exceptions import WorkflowError

import fiber
from fiber import sensitivity as fsens
from fiber.figures import FIG2_FIELDS
from fiber.solvers import INTEGRATORS
from fiber.study import RunSpec

RUNS_DIR = "results/runs"
TABLES_DIR = "results/tables"
FIGURES_DIR = "results/figures"
LOGS_DIR = "results/logs"
BENCH_DIR = "results/benchmarks"
CONDITIONS = ("wt", "null")
PLACEMENTS = ("random", "ecm", "central")
FRACTION = {"wt": 1.0, "null": 0.0}


def config_error(key, message):
    raise WorkflowError(f"Invalid config: '{key}': {message}")


def _num(x):
    return f"{float(x):g}"


# ---------------------------------------------------------------- config checks
try:
    BASE = fiber.Params.create(**(config["model"] or {}))
except fiber.ParameterError as exc:
    config_error("model", str(exc))
try:
    PASSIVE = fiber.PassiveStretch.create(**(config["protocols"]["passive"] or {}))
except fiber.ParameterError as exc:
    config_error("protocols.passive", str(exc))
try:
    FIXED_END = fiber.FixedEnd.create(**(config["protocols"]["fixed_end"] or {}))
except fiber.ParameterError as exc:
    config_error("protocols.fixed_end", str(exc))

INTEGRATOR = config["integrator"]
if INTEGRATOR not in INTEGRATORS:
    config_error(
        "integrator",
        f"unknown integrator {INTEGRATOR!r}; allowed: {', '.join(INTEGRATORS)}",
    )
N_FIXED = config["fixed_end"]["seeds"]
SEEDS = {
    "passive": list(range(1, config["passive"]["seeds"] + 1)),
    "fixed_end": list(range(1, N_FIXED + 1)),
}
for study in ("desmin_study", "sensitivity", "length_tension", "mesh_check"):
    n = config[study]["seeds"]
    if n > N_FIXED:
        config_error(
            f"{study}.seeds",
            f"{n} exceeds fixed_end.seeds ({N_FIXED}); the study reuses the fixed-end "
            "wild-type/null runs of the same seeds",
        )
    SEEDS[study] = list(range(1, n + 1)) if config[study]["enabled"] else []

DESMIN = config["desmin_study"]
for i, f in enumerate(DESMIN["fractions"]):
    if not 0.0 < float(f) < 1.0:
        config_error(
            f"desmin_study.fractions[{i}]",
            f"{f} is not in (0, 1); 0 and 1 are the null and wild-type runs",
        )
for i, p in enumerate(DESMIN["placements"]):
    if p not in PLACEMENTS:
        config_error(
            f"desmin_study.placements[{i}]",
            f"unknown placement {p!r}; known: {', '.join(PLACEMENTS)}",
        )
FRACTIONS = [_num(f) for f in DESMIN["fractions"]] if DESMIN["enabled"] else []
if len(set(FRACTIONS)) != len(FRACTIONS):
    config_error("desmin_study.fractions", "fractions repeat")
DESMIN_PLACEMENTS = list(DESMIN["placements"]) if DESMIN["enabled"] else []

SENS = config["sensitivity"]
if SENS["parameters"] == "all":
    SENS_PARAMETERS = list(fsens.NAMES) if SENS["enabled"] else []
else:
    for i, name in enumerate(SENS["parameters"]):
        if name not in fsens.NAMES:
            config_error(
                f"sensitivity.parameters[{i}]",
                f"unknown parameter {name!r}; known: {', '.join(fsens.NAMES)}",
            )
    SENS_PARAMETERS = list(SENS["parameters"]) if SENS["enabled"] else []
for name in SENS_PARAMETERS:
    for d in fsens.DIRECTIONS:
        try:
            fsens.perturb(BASE, name, d, SENS["change"])
        except fiber.ParameterError as exc:
            config_error("sensitivity.change", f"{name} {d}: {exc}")

LT = config["length_tension"]
LT_POINTS = [_num(x) for x in LT["sl_activation_um"]] if LT["enabled"] else []
for i, sl in enumerate(LT_POINTS):
    try:
        fiber.FixedEnd.create(
            **{**FIXED_END.model_dump(), "sl_activation_um": float(sl)}
        )
    except fiber.ParameterError as exc:
        config_error(f"length_tension.sl_activation_um[{i}]", str(exc))

MESH = config["mesh_check"]
# scale 1 (the fixed-end runs themselves) is always part of the comparison
MESH_SCALES = (
    sorted({_num(s) for s in MESH["scales"]} | {"1"}, key=float)
    if MESH["enabled"]
    else []
)


def mesh_params(scale):
    s = float(scale)
    return BASE.replace(
        n_myofibrils=max(2, round(BASE.n_myofibrils * s)),
        n_sarcomeres=max(2, round(BASE.n_sarcomeres * s)),
    )


for i, s in enumerate(MESH_SCALES):
    try:
        mesh_params(s)
    except fiber.ParameterError as exc:
        config_error(f"mesh_check.scales[{i}]", str(exc))

FIGURES = config["figures"]
# the schema checks every style key and type; colours need matplotlib to be checked
for name, block in FIGURES.items():
    block = block or {}
    colors = {k: block[k] for k in ("wt_color", "null_color") if k in block}
    colors.update({f"colors.{k}": v for k, v in (block.get("colors") or {}).items()})
    for key, value in colors.items():
        if not is_color_like(value):
            config_error(
                f"figures.{name}.{key}",
                f"{value!r} is not a matplotlib colour (a name such as 'black', "
                "'#rrggbb' or a grey level such as '0.5')",
            )


def style(name):
    """Style of one figure: the common block updated by the figure's own block."""
    return {**(FIGURES.get("common") or {}), **(FIGURES.get(name) or {})}


# ---------------------------------------------------------------- paths
def passive_path(condition, seed):
    return f"{RUNS_DIR}/passive/{condition}/seed{seed}.parquet"


def fixed_end_path(condition, seed):
    return f"{RUNS_DIR}/fixed-end/{condition}/seed{seed}.parquet"


def desmin_path(fraction, placement, seed):
    return f"{RUNS_DIR}/desmin/{fraction}/{placement}/seed{seed}.parquet"


def sensitivity_path(parameter, direction, seed):
    return f"{RUNS_DIR}/sensitivity/{parameter}/{direction}/seed{seed}.parquet"


def lt_path(sl, condition, seed):
    if float(sl) == FIXED_END.sl_activation_um:
        return fixed_end_path(condition, seed)  # the fixed-end study already ran it
    return f"{RUNS_DIR}/length-tension/{sl}/{condition}/seed{seed}.parquet"


def mesh_path(scale, condition, seed):
    if float(scale) == 1.0:
        return fixed_end_path(condition, seed)
    return f"{RUNS_DIR}/mesh/{scale}/{condition}/seed{seed}.parquet"


# ---------------------------------------------------------------- run registry
# path -> labels of every run per study (aggregates pass them to fiber.aggregate)
def _registry():
    reg = {
        k: {} for k in ("passive", "fixed-end", "desmin", "sensitivity", "lt", "mesh")
    }
    for c in CONDITIONS:
        for s in SEEDS["passive"]:
            reg["passive"][passive_path(c, s)] = {"study": "passive"}
        for s in SEEDS["fixed_end"]:
            reg["fixed-end"][fixed_end_path(c, s)] = {"study": "fixed-end"}
    for f in FRACTIONS:
        for p in DESMIN_PLACEMENTS:
            for s in SEEDS["desmin_study"]:
                reg["desmin"][desmin_path(f, p, s)] = {"study": "desmin"}
    for name in SENS_PARAMETERS:
        for d in fsens.DIRECTIONS:
            for s in SEEDS["sensitivity"]:
                reg["sensitivity"][sensitivity_path(name, d, s)] = {
                    "study": "sensitivity",
                    "parameter": name,
                    "direction": d,
                }
    for sl in LT_POINTS:
        for c in CONDITIONS:
            for s in SEEDS["length_tension"]:
                reg["lt"][lt_path(sl, c, s)] = {"study": "length-tension"}
    for sc in MESH_SCALES:
        for c in CONDITIONS:
            for s in SEEDS["mesh_check"]:
                reg["mesh"][mesh_path(sc, c, s)] = {
                    "study": "mesh",
                    "mesh_scale": float(sc),
                }
    return reg


REGISTRY = _registry()


def runs(*studies):
    return [p for st in studies for p in REGISTRY[st]]


def labels(*studies):
    return [REGISTRY[st][p] for st in studies for p in REGISTRY[st]]


def sensitivity_baseline():
    return [fixed_end_path("wt", s) for s in SEEDS["sensitivity"]]


# ---------------------------------------------------------------- job specs
def _spec(protocol, fraction, placement, seed, params):
    return RunSpec.create(
        protocol=protocol,
        desmin=fiber.Desmin.create(fraction=fraction, placement=placement),
        seed=int(seed),
        params=params,
        integrator=INTEGRATOR,
    ).to_dict()


def spec_passive(wildcards):
    return _spec(PASSIVE, FRACTION[wildcards.condition], "random", wildcards.seed, BASE)


def spec_fixed_end(wildcards):
    return _spec(
        FIXED_END, FRACTION[wildcards.condition], "random", wildcards.seed, BASE
    )


def spec_desmin(wildcards):
    return _spec(
        FIXED_END, float(wildcards.fraction), wildcards.placement, wildcards.seed, BASE
    )


def spec_sensitivity(wildcards):
    params = fsens.perturb(
        BASE, wildcards.parameter, wildcards.direction, SENS["change"]
    )
    return _spec(FIXED_END, 1.0, "random", wildcards.seed, params)


def spec_length_tension(wildcards):
    protocol = fiber.FixedEnd.create(
        **{**FIXED_END.model_dump(), "sl_activation_um": float(wildcards.sl)}
    )
    return _spec(
        protocol, FRACTION[wildcards.condition], "random", wildcards.seed, BASE
    )


def spec_mesh(wildcards):
    params = mesh_params(wildcards.scale)
    return _spec(
        FIXED_END, FRACTION[wildcards.condition], "random", wildcards.seed, params
    )


def fig2_model():
    """Only the Params fields Fig 2 draws from."""
    return {k: getattr(BASE, k) for k in FIG2_FIELDS}


def table_outputs(*names):
    return [f"{TABLES_DIR}/{n}.{ext}" for n in names for ext in ("csv", "parquet")]


# Tables the validation report reads (fiber.validation).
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
    if LT_POINTS:
        names.append("length_tension_stats")
    if MESH_SCALES:
        names.append("mesh_check")
    return {n: f"{TABLES_DIR}/{n}.parquet" for n in names}
