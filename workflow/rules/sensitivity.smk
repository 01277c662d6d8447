# Table 1: each parameter +/- change on wild-type fixed-end fibers of the baseline seeds; one
# job per direction (every parameter, all seeds: fiber.design). A disabled study lists no
# parameter, and the rule, never requested then, keeps every name in its pattern.
SENSITIVITY_PARAMETERS = DESIGN.sensitivity_parameters or list(fiber.sensitivity.NAMES)


rule simulate_sensitivity:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("sensitivity", SENSITIVITY_PARAMETERS, "{direction}"),
    log:
        f"{LOGS_DIR}/simulate_sensitivity/{{direction}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_sensitivity/{{direction}}.tsv"
    wildcard_constraints:
        direction="|".join(fiber.sensitivity.DIRECTIONS),
    priority: 23  # ~35 s each: with the longest descending-limb points (lt_priority)
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        specs=batch_specs("sensitivity", SENSITIVITY_PARAMETERS, "{direction}"),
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
        code=fiber.provenance.source_fingerprint("aggregate"),
        labels=[{"study": "fixed-end"}] * len(sensitivity_baseline())
        + labels("sensitivity"),
    script:
        "../scripts/aggregate.py"
