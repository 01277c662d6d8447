# One job per batch: all seeds of one condition, simulated in one process (fiber.design).
# Each run still writes its own self-describing Parquet file (fiber.Result).


wildcard_constraints:
    condition="wt|null",
    fraction=r"0\.\d+",
    placement="random|ecm|central|nearest_ecm",
    sl=r"\d+(\.\d+)?",
    scale=r"\d+(\.\d+)?",


rule simulate_passive:
    output:
        batch_outputs("passive", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_passive/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_passive/{{condition}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        specs=batch_specs("passive", "{condition}"),
    script:
        "../scripts/simulate.py"


rule simulate_fixed_end:
    output:
        batch_outputs("fixed-end", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_fixed_end/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_fixed_end/{{condition}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        specs=batch_specs("fixed-end", "{condition}"),
    script:
        "../scripts/simulate.py"


rule simulate_desmin:
    output:
        batch_outputs("desmin", "{fraction}", "{placement}"),
    log:
        f"{LOGS_DIR}/simulate_desmin/{{fraction}}/{{placement}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_desmin/{{fraction}}/{{placement}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        specs=batch_specs("desmin", "{fraction}", "{placement}"),
    script:
        "../scripts/simulate.py"


# The descending-limb points are the longest jobs of the design: start them first.
rule simulate_length_tension:
    output:
        batch_outputs("lt", "{sl}", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_length_tension/{{sl}}/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_length_tension/{{sl}}/{{condition}}.tsv"
    priority: 10
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        specs=batch_specs("lt", "{sl}", "{condition}"),
    script:
        "../scripts/simulate.py"


rule simulate_mesh:
    output:
        batch_outputs("mesh", "{scale}", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_mesh/{{scale}}/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_mesh/{{scale}}/{{condition}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        specs=batch_specs("mesh", "{scale}", "{condition}"),
    script:
        "../scripts/simulate.py"
