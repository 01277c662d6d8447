# Scale study (fiber.studies.scale; docs/explanation/conjectures.md; S-1..S-3): the paper's findings on
# planar sheets and hexagonal bundles of growing size, and the Discussion's conjectures C1-C3.
#   snakemake -j2 --configfile config/scale.yaml
# One job per fiber, protocol and condition (all seeds, one Parquet file each); the large
# fiber (wild type and null) is the opt-in target scale_large.


rule scale_simulate:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        scale_outputs(False),
    log:
        f"{LOGS_DIR}/scale_simulate/{{fiber}}/{{protocol}}/{{label}}.log",
    benchmark:
        f"{BENCH_DIR}/scale_simulate/{{fiber}}/{{protocol}}/{{label}}.tsv"
    wildcard_constraints:
        fiber=one_of(f.tag for f in SCALE.fibers),
        protocol="passive|fixed-end",
        label=r"wt|null|ecm_links|0\.\d+-(ecm|random|central)",
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=scale_specs(False),
    script:
        "../scripts/simulate.py"


rule scale_simulate_large:
    input:
        kernels=ancient(KERNELS_READY),
    output:
        scale_outputs(True),
    log:
        f"{LOGS_DIR}/scale_simulate_large/{{fiber}}/{{protocol}}/{{label}}.log",
    benchmark:
        f"{BENCH_DIR}/scale_simulate_large/{{fiber}}/{{protocol}}/{{label}}.tsv"
    wildcard_constraints:
        fiber=one_of(f.tag for f in SCALE.large),
        protocol="fixed-end",
        label="wt|null",
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("simulate.py"),
        specs=scale_specs(True),
    script:
        "../scripts/simulate.py"


rule scale_tables:
    input:
        SCALE.paths(),
    output:
        **scale_table_outputs(
            "scale_runs", "scale_fibers", "scale_attenuation", "scale_verdicts"
        ),
    log:
        f"{LOGS_DIR}/scale_tables.log",
    benchmark:
        f"{BENCH_DIR}/scale_tables.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("scale_tables.py"),
        out_dir=lambda w, output: str(Path(output[0]).parents[1]),
        large=False,
    script:
        "../scripts/scale_tables.py"


rule scale_large_tables:
    input:
        SCALE.paths(),
        SCALE.paths(large=True),
    output:
        **scale_table_outputs("scale_large_runs", "scale_large"),
    log:
        f"{LOGS_DIR}/scale_large_tables.log",
    benchmark:
        f"{BENCH_DIR}/scale_large_tables.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("scale_tables.py"),
        out_dir=lambda w, output: str(Path(output[0]).parents[1]),
        large=True,
    script:
        "../scripts/scale_tables.py"


rule scale_report:
    input:
        **scale_report_input(),
    output:
        **scale_figures(),
        page="results/scale.md",
    log:
        f"{LOGS_DIR}/scale_report.log",
    benchmark:
        f"{BENCH_DIR}/scale_report.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("scale_report.py"),
        reduced=config.get("reduced"),
        seeds=len(SCALE.seeds),
    script:
        "../scripts/scale_report.py"


# Z-disks of the largest bundle through its fixed-end run, wild type beside null
rule scale_animation:
    input:
        SCALE.section_runs() or [],
    output:
        f"{SCALE_DIR}/figures/scale_animation.gif",
    log:
        f"{LOGS_DIR}/scale_animation.log",
    benchmark:
        f"{BENCH_DIR}/scale_animation.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("scale_animation.py"),
    script:
        "../scripts/scale_animation.py"
