# results/validation.md: every finding of the paper against this model (fiber.validation).


rule validation:
    input:
        unpack(lambda wildcards: validation_tables()),
        passive_runs=runs("passive"),
    output:
        report="results/validation.md",
        table=f"{TABLES_DIR}/validation.csv",
    log:
        f"{LOGS_DIR}/validation.log",
    benchmark:
        f"{BENCH_DIR}/validation.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("validation"),
    script:
        "../scripts/validation.py"
