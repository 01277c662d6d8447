# Global sensitivity (fiber.studies.global_sensitivity): Morris screening of every factor, then Sobol
# indices of the factors that matter. One job per sample point; each writes one Parquet file
# (its runs as rows, outputs and verdicts in the metadata). Enabled by config/global.yaml.


def sobol_selection_input():
    """The screening's choice of factors, when the Sobol stage takes it (factors: auto)."""
    if GLOBAL.enabled and GLOBAL.sobol["factors"] == "auto":
        return {"selected": GLOBAL.selected_path()}
    return {}


def global_point_params(stage):
    """What a point depends on: its sample row (Morris and the default point; Sobol rows follow
    from the selection input and the stage settings), the seeds, protocols and integrator.
    """

    def params(wildcards):
        common = {
            "stage": stage or wildcards.stage,
            "seeds": GLOBAL.seeds,
            "integrator": GLOBAL.integrator,
            "protocols": {
                "passive": GLOBAL.passive.model_dump(),
                "fixed_end": GLOBAL.fixed_end.model_dump(),
            },
        }
        if stage == "sobol":
            return {**common, "sobol": GLOBAL.sobol}
        point = GLOBAL.points(wildcards.stage)[int(wildcards.point)]
        return {**common, "overrides": point.overrides, "unit": list(point.unit)}

    return params


def global_points(stage):
    return [GLOBAL.point_path(stage, i) for i in range(GLOBAL.n_points(stage))]


# Morris points and the default parameter set's point.
rule global_point:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        f"{GLOBAL_DIR}/{{stage}}/points/{{point}}.parquet",
    log:
        f"{LOGS_DIR}/global_point/{{stage}}/{{point}}.log",
    benchmark:
        f"{BENCH_DIR}/global_point/{{stage}}/{{point}}.tsv"
    wildcard_constraints:
        stage="default|morris",
        point=r"\d{4}",
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("global_point.py"),
        out_dir=GLOBAL_DIR,
        point=global_point_params(None),
    script:
        "../scripts/global_point.py"


# Sobol points: their rows follow from the factors the screening selected.
rule global_point_sobol:
    input:
        **sobol_selection_input(),
        kernels=ancient(KERNELS_READY),
    output:
        f"{GLOBAL_DIR}/sobol/points/{{point}}.parquet",
    log:
        f"{LOGS_DIR}/global_point/sobol/{{point}}.log",
    benchmark:
        f"{BENCH_DIR}/global_point/sobol/{{point}}.tsv"
    wildcard_constraints:
        point=r"\d{4}",
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("global_point.py"),
        out_dir=GLOBAL_DIR,
        point=global_point_params("sobol"),
    script:
        "../scripts/global_point.py"


rule global_default:
    input:
        points=global_points("default"),
    output:
        points=f"{GLOBAL_DIR}/default_points.parquet",
        csv=f"{GLOBAL_DIR}/default_points.csv",
    log:
        f"{LOGS_DIR}/global_default.log",
    benchmark:
        f"{BENCH_DIR}/global_default.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("global_analysis.py"),
        out_dir=GLOBAL_DIR,
        stage="default",
    script:
        "../scripts/global_analysis.py"


rule global_screening:
    input:
        points=global_points("morris"),
    output:
        points=f"{GLOBAL_DIR}/morris_points.parquet",
        points_csv=f"{GLOBAL_DIR}/morris_points.csv",
        analysis=f"{GLOBAL_DIR}/morris.parquet",
        analysis_csv=f"{GLOBAL_DIR}/morris.csv",
        selected=GLOBAL.selected_path(),
    log:
        f"{LOGS_DIR}/global_screening.log",
    benchmark:
        f"{BENCH_DIR}/global_screening.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("global_analysis.py"),
        out_dir=GLOBAL_DIR,
        stage="morris",
        sobol=GLOBAL.sobol,
    script:
        "../scripts/global_analysis.py"


rule global_sobol:
    input:
        **sobol_selection_input(),
        points=global_points("sobol"),
    output:
        points=f"{GLOBAL_DIR}/sobol_points.parquet",
        points_csv=f"{GLOBAL_DIR}/sobol_points.csv",
        analysis=f"{GLOBAL_DIR}/sobol.parquet",
        analysis_csv=f"{GLOBAL_DIR}/sobol.csv",
    log:
        f"{LOGS_DIR}/global_sobol.log",
    benchmark:
        f"{BENCH_DIR}/global_sobol.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("global_analysis.py"),
        out_dir=GLOBAL_DIR,
        stage="sobol",
    script:
        "../scripts/global_analysis.py"


# Joint calibration: a set proposed from all points, simulated with more seeds beside the
# default set.
rule global_calibration:
    input:
        **(
            {"sobol_points": f"{GLOBAL_DIR}/sobol_points.parquet"}
            if GLOBAL.sobol["enabled"]
            else {}
        ),
        morris_points=f"{GLOBAL_DIR}/morris_points.parquet",
        selected=GLOBAL.selected_path(),
    output:
        summary=f"{GLOBAL_DIR}/calibration.json",
        checked=f"{GLOBAL_DIR}/calibration_points.parquet",
        checked_csv=f"{GLOBAL_DIR}/calibration_points.csv",
    log:
        f"{LOGS_DIR}/global_calibration.log",
    benchmark:
        f"{BENCH_DIR}/global_calibration.tsv"
    conda:
        "../envs/fiber.yaml"
    threads: 2
    params:
        code=script_code("global_calibration.py"),
        out_dir=GLOBAL_DIR,
        calibration={
            **GLOBAL.calibration,
            "candidates": fiber.studies.global_sensitivity.calibration.n_candidates(
                GLOBAL
            ),
        },
        seeds=GLOBAL.seeds,
    script:
        "../scripts/global_calibration.py"


def global_report_inputs():
    out = {
        "morris_points": f"{GLOBAL_DIR}/morris_points.parquet",
        "morris": f"{GLOBAL_DIR}/morris.parquet",
        "selected": GLOBAL.selected_path(),
        "default": f"{GLOBAL_DIR}/default_points.parquet",
    }
    if GLOBAL.sobol["enabled"]:
        out["sobol_points"] = f"{GLOBAL_DIR}/sobol_points.parquet"
        out["sobol"] = f"{GLOBAL_DIR}/sobol.parquet"
    if GLOBAL.calibration["enabled"]:
        out["calibration"] = f"{GLOBAL_DIR}/calibration.json"
        out["calibration_points"] = f"{GLOBAL_DIR}/calibration_points.parquet"
    return out


def global_report_outputs():
    out = {
        "page": "results/global_sensitivity.md",
        "morris_png": f"{FIGURES_DIR}/global_morris.png",
        "morris_pdf": f"{FIGURES_DIR}/global_morris.pdf",
    }
    if GLOBAL.sobol["enabled"]:
        out["sobol_png"] = f"{FIGURES_DIR}/global_sobol.png"
        out["sobol_pdf"] = f"{FIGURES_DIR}/global_sobol.pdf"
    return out


rule global_report:
    input:
        **global_report_inputs(),
    output:
        **global_report_outputs(),
    log:
        f"{LOGS_DIR}/global_report.log",
    benchmark:
        f"{BENCH_DIR}/global_report.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("global_report.py"),
        reduced=config.get("reduced"),
        setup={
            "mesh": f"{GLOBAL.base.n_myofibrils} x {GLOBAL.base.n_sarcomeres}",
            "seeds": len(GLOBAL.seeds),
            "runs_per_point": GLOBAL.runs_per_point(),
            "trajectories": GLOBAL.morris["trajectories"],
            "levels": GLOBAL.morris["levels"],
        },
    script:
        "../scripts/global_report.py"
