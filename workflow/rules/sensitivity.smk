# Table 1: each parameter +/- change on wild-type fixed-end fibers of the baseline seeds; one
# job per direction (every parameter, all seeds: fiber.studies.paper.design); none if the study is disabled.
if DESIGN.sensitivity_parameters:

    rule simulate_sensitivity:
        input:
            kernels=ancient(KERNELS_READY),
        output:
            batch_outputs("sensitivity", DESIGN.sensitivity_parameters, "{direction}"),
        log:
            f"{LOGS_DIR}/simulate_sensitivity/{{direction}}.log",
        benchmark:
            f"{BENCH_DIR}/simulate_sensitivity/{{direction}}.tsv"
        wildcard_constraints:
            direction=one_of(fiber.studies.paper.sensitivity.DIRECTIONS),
        priority: 23  # ~35 s each: with the longest descending-limb points (length_tension_priority)
        conda:
            "../envs/fiber.yaml"
        params:
            code=script_code("simulate.py"),
            specs=batch_specs(
                "sensitivity", DESIGN.sensitivity_parameters, "{direction}"
            ),
        script:
            "../scripts/simulate.py"


rule aggregate_sensitivity:
    input:
        runs=sensitivity_baseline() + runs("sensitivity"),
    output:
        csv=report(
            f"{TABLES_DIR}/sensitivity.csv",
            caption="../report/table1.rst",
            category="Tables",
        ),
        parquet=f"{TABLES_DIR}/sensitivity.parquet",
        table1=f"{TABLES_DIR}/table1.md",
    log:
        f"{LOGS_DIR}/aggregate_sensitivity.log",
    benchmark:
        f"{BENCH_DIR}/aggregate_sensitivity.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("aggregate.py"),
        reduced=config.get("reduced"),
        labels=[{"study": "fixed-end"}] * len(sensitivity_baseline())
        + labels("sensitivity"),
    script:
        "../scripts/aggregate.py"
