# Eccentric study (fiber.studies.eccentric; docs/explanation/injury.md; M-20..M-22, E-1, E-2):
# repeated lengthening contractions of wild type, null and partial desmin, and whether the
# model reproduces Sam et al. 2000 and Palmisano et al. under either injury reading.
#   snakemake -j2 --configfile config/eccentric.yaml
# One job per condition (all seeds, one Parquet file each).


rule eccentric_simulate:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        eccentric_outputs(),
    log:
        f"{LOGS_DIR}/eccentric_simulate/{{fiber}}/{{case}}/{{label}}.log",
    benchmark:
        f"{BENCH_DIR}/eccentric_simulate/{{fiber}}/{{case}}/{{label}}.tsv"
    wildcard_constraints:
        fiber=one_of([ECCENTRIC.tag] if ECCENTRIC.enabled else []),
        case=r"s[0-9.]+-v[0-9.]+-d[0-9.]+",
        label=r"wt|null|0\.\d+-(ecm|random|central)",
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=eccentric_specs,
    script:
        "../scripts/simulate.py"


rule eccentric_tables:
    input:
        ECCENTRIC.paths(),
    output:
        **eccentric_table_outputs(*ECC_TABLES),
    log:
        f"{LOGS_DIR}/eccentric_tables.log",
    benchmark:
        f"{BENCH_DIR}/eccentric_tables.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("eccentric_tables.py"),
        out_dir=lambda w, output: str(Path(output[0]).parents[1]),
    script:
        "../scripts/eccentric_tables.py"


rule eccentric_report:
    input:
        **{
            k: v
            for k, v in eccentric_table_outputs(*ECC_TABLES).items()
            if k.endswith("parquet")
        },
    output:
        **eccentric_figures(),
        page="results/eccentric.md",
    log:
        f"{LOGS_DIR}/eccentric_report.log",
    benchmark:
        f"{BENCH_DIR}/eccentric_report.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("eccentric_report.py"),
        reduced=config.get("reduced"),
        seeds=len(ECCENTRIC.seeds),
    script:
        "../scripts/eccentric_report.py"
