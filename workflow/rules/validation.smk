# results/validation.md: every finding of the paper against this model (fiber.studies.paper.validation).


rule validation:
    input:
        unpack(lambda wildcards: validation_tables()),
        passive_runs=runs("passive"),
    output:
        report=report(
            "results/validation.md",
            caption="../report/validation.rst",
            category="Validation",
        ),
        table=report(
            f"{TABLES_DIR}/validation.csv",
            caption="../report/validation_table.rst",
            category="Validation",
        ),
    log:
        f"{LOGS_DIR}/validation.log",
    benchmark:
        f"{BENCH_DIR}/validation.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("validation.py"),
        reduced=config.get("reduced"),
    script:
        "../scripts/validation.py"
