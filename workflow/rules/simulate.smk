# One job per batch: all seeds of one condition, simulated in one process (fiber.studies.paper.design).
# Each run still writes its own self-describing Parquet file (fiber.Result).


wildcard_constraints:
    condition="wt|null",
    fraction=r"0\.\d+",
    sl=r"\d+(\.\d+)?",
    scale=r"\d+(\.\d+)?",


# The kernels are compiled once, by fiber.numerics.warmup in a process without pandas and pyarrow,
# before any simulation: concurrent first jobs would each compile them, at ~450 MB each.
rule compile_kernels:
    output:
        touch(KERNELS_READY),
    log:
        f"{LOGS_DIR}/compile_kernels.log",
    benchmark:
        f"{BENCH_DIR}/compile_kernels.tsv"
    priority: 100
    conda:
        "../envs/fiber.yaml"
    params:
        # only the paths the config's runs take: its integrator, and the sparse solvers if a
        # run needs them
        flags=" ".join(
            [f"--integrator {DESIGN.integrator}"]
            + ([] if SPARSE_KERNELS else ["--no-sparse"])
        ),
    shell:
        f"{shlex.quote(sys.executable)} -m fiber.numerics.warmup {{params.flags}} > {{log}} 2>&1"


rule simulate_passive:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("passive", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_passive/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_passive/{{condition}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=batch_specs("passive", "{condition}"),
    script:
        "../scripts/simulate.py"


rule simulate_fixed_end:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("fixed-end", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_fixed_end/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_fixed_end/{{condition}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=batch_specs("fixed-end", "{condition}"),
    script:
        "../scripts/simulate.py"


# One job per fraction: every drawn placement, all seeds.
rule simulate_desmin:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("desmin", "{fraction}", DESMIN_PLACEMENTS),
    log:
        f"{LOGS_DIR}/simulate_desmin/{{fraction}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_desmin/{{fraction}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=batch_specs("desmin", "{fraction}", DESMIN_PLACEMENTS),
    script:
        "../scripts/simulate.py"


# Exactly the links of the two ECM interfaces (finding 12), all seeds.
rule simulate_desmin_interface:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("desmin", "{fraction}", "nearest_ecm"),
    log:
        f"{LOGS_DIR}/simulate_desmin_interface/{{fraction}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_desmin_interface/{{fraction}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=batch_specs("desmin", "{fraction}", "nearest_ecm"),
    script:
        "../scripts/simulate.py"


# Beyond the fixed-end SL sarcomeres pop and a point takes 10-50 s: one job per point and
# condition, the longest first (length_tension_priority).
rule simulate_length_tension:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("length_tension", "{sl}", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_length_tension/{{sl}}/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_length_tension/{{sl}}/{{condition}}.tsv"
    wildcard_constraints:
        sl=one_of(DESIGN.length_tension_beyond),
    priority: length_tension_priority
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=batch_specs("length_tension", "{sl}", "{condition}"),
    script:
        "../scripts/simulate.py"


# Short of it nothing pops: every such point of one condition is one job (fiber.studies.paper.design).
if DESIGN.length_tension_short:

    rule simulate_length_tension_short:
        input:
            kernels=ancient(KERNELS_READY),
        output:
            batch_outputs("length_tension", DESIGN.length_tension_short, "{condition}"),
        log:
            f"{LOGS_DIR}/simulate_length_tension_short/{{condition}}.log",
        benchmark:
            f"{BENCH_DIR}/simulate_length_tension_short/{{condition}}.tsv"
        conda:
            "../envs/fiber.yaml"
        params:
            code=script_code("simulate.py"),
            specs=batch_specs(
                "length_tension", DESIGN.length_tension_short, "{condition}"
            ),
        script:
            "../scripts/simulate.py"


rule simulate_mesh:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        batch_outputs("mesh", "{scale}", "{condition}"),
    log:
        f"{LOGS_DIR}/simulate_mesh/{{scale}}/{{condition}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_mesh/{{scale}}/{{condition}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=batch_specs("mesh", "{scale}", "{condition}"),
    script:
        "../scripts/simulate.py"
