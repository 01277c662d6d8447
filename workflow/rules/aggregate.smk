# Tidy tables under results/tables/ (CSV and Parquet), each from only the runs it needs.


rule aggregate_passive:
    input:
        runs=runs("passive"),
    output:
        table_outputs(
            "passive_stagger",
            "passive_stagger_stats",
            "passive_zdisk",
            "passive_zdisk_stats",
        ),
    log:
        f"{LOGS_DIR}/aggregate_passive.log",
    benchmark:
        f"{BENCH_DIR}/aggregate_passive.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("aggregate.py"),
        labels=labels("passive"),
    script:
        "../scripts/aggregate.py"


rule aggregate_fixed_end:
    input:
        runs=runs("fixed-end"),
    output:
        table_outputs(
            "fixed_end_stagger",
            "fixed_end_stagger_stats",
            "fixed_end_zdisk",
            "fixed_end_zdisk_stats",
            "fixed_end_force",
            "fixed_end_sl_trace",
            "fixed_end_sarcomeres",
        ),
    log:
        f"{LOGS_DIR}/aggregate_fixed_end.log",
    benchmark:
        f"{BENCH_DIR}/aggregate_fixed_end.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("aggregate.py"),
        labels=labels("fixed-end"),
    script:
        "../scripts/aggregate.py"


rule aggregate_stress:
    input:
        runs=runs("fixed-end", "desmin"),
    output:
        table_outputs("fixed_end_stress", *(["desmin_summary"] if FRACTIONS else [])),
    log:
        f"{LOGS_DIR}/aggregate_stress.log",
    benchmark:
        f"{BENCH_DIR}/aggregate_stress.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("aggregate.py"),
        labels=labels("fixed-end", "desmin"),
    script:
        "../scripts/aggregate.py"


rule aggregate_length_tension:
    input:
        runs=runs("length_tension"),
    output:
        table_outputs("length_tension", "length_tension_stats"),
    log:
        f"{LOGS_DIR}/aggregate_length_tension.log",
    benchmark:
        f"{BENCH_DIR}/aggregate_length_tension.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("aggregate.py"),
        labels=labels("length_tension"),
    script:
        "../scripts/aggregate.py"


rule aggregate_mesh:
    input:
        runs=runs("mesh"),
    output:
        table_outputs("mesh_check"),
    log:
        f"{LOGS_DIR}/aggregate_mesh.log",
    benchmark:
        f"{BENCH_DIR}/aggregate_mesh.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("aggregate.py"),
        labels=labels("mesh"),
    script:
        "../scripts/aggregate.py"
