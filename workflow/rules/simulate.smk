# One job per simulation; each writes one self-describing Parquet file (fiber.Result).


wildcard_constraints:
    condition="wt|null",
    seed=r"\d+",
    fraction=r"0\.\d+",
    placement="random|ecm|central",
    sl=r"\d+(\.\d+)?",
    scale=r"\d+(\.\d+)?",


rule simulate_passive:
    output:
        f"{RUNS_DIR}/passive/{{condition}}/seed{{seed}}.parquet",
    log:
        f"{LOGS_DIR}/simulate_passive/{{condition}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_passive/{{condition}}/seed{{seed}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        spec=spec_passive,
    script:
        "../scripts/simulate.py"


rule simulate_fixed_end:
    output:
        f"{RUNS_DIR}/fixed-end/{{condition}}/seed{{seed}}.parquet",
    log:
        f"{LOGS_DIR}/simulate_fixed_end/{{condition}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_fixed_end/{{condition}}/seed{{seed}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        spec=spec_fixed_end,
    script:
        "../scripts/simulate.py"


rule simulate_desmin:
    output:
        f"{RUNS_DIR}/desmin/{{fraction}}/{{placement}}/seed{{seed}}.parquet",
    log:
        f"{LOGS_DIR}/simulate_desmin/{{fraction}}/{{placement}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_desmin/{{fraction}}/{{placement}}/seed{{seed}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        spec=spec_desmin,
    script:
        "../scripts/simulate.py"


rule simulate_length_tension:
    output:
        f"{RUNS_DIR}/length-tension/{{sl}}/{{condition}}/seed{{seed}}.parquet",
    log:
        f"{LOGS_DIR}/simulate_length_tension/{{sl}}/{{condition}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_length_tension/{{sl}}/{{condition}}/seed{{seed}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        spec=spec_length_tension,
    script:
        "../scripts/simulate.py"


rule simulate_mesh:
    output:
        f"{RUNS_DIR}/mesh/{{scale}}/{{condition}}/seed{{seed}}.parquet",
    log:
        f"{LOGS_DIR}/simulate_mesh/{{scale}}/{{condition}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH_DIR}/simulate_mesh/{{scale}}/{{condition}}/seed{{seed}}.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=fiber.provenance.source_fingerprint("simulation"),
        spec=spec_mesh,
    script:
        "../scripts/simulate.py"
