# Figures as PNG (in the report) and PDF; each job's params hold only its own style.


rule fig2:
    output:
        png=report(
            f"{FIGURES_DIR}/fig2.png", caption="../report/fig2.rst", category="Figures"
        ),
        pdf=f"{FIGURES_DIR}/fig2.pdf",
    log:
        f"{LOGS_DIR}/fig2.log",
    benchmark:
        f"{BENCH_DIR}/fig2.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="fig2",
        model=fig2_model(),
        style=style("fig2"),
    script:
        "../scripts/figure.py"


rule fig3:
    input:
        fixed_end_sarcomeres=f"{TABLES_DIR}/fixed_end_sarcomeres.parquet",
    output:
        png=report(
            f"{FIGURES_DIR}/fig3.png", caption="../report/fig3.rst", category="Figures"
        ),
        pdf=f"{FIGURES_DIR}/fig3.pdf",
    log:
        f"{LOGS_DIR}/fig3.log",
    benchmark:
        f"{BENCH_DIR}/fig3.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="fig3",
        style=style("fig3"),
    script:
        "../scripts/figure.py"


rule fig4:
    input:
        passive_stagger_stats=f"{TABLES_DIR}/passive_stagger_stats.parquet",
        passive_zdisk_stats=f"{TABLES_DIR}/passive_zdisk_stats.parquet",
    output:
        png=report(
            f"{FIGURES_DIR}/fig4.png", caption="../report/fig4.rst", category="Figures"
        ),
        pdf=f"{FIGURES_DIR}/fig4.pdf",
    log:
        f"{LOGS_DIR}/fig4.log",
    benchmark:
        f"{BENCH_DIR}/fig4.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="fig4",
        style=style("fig4"),
    script:
        "../scripts/figure.py"


rule fig5:
    input:
        fixed_end_sl_trace=f"{TABLES_DIR}/fixed_end_sl_trace.parquet",
        fixed_end_force=f"{TABLES_DIR}/fixed_end_force.parquet",
    output:
        png=report(
            f"{FIGURES_DIR}/fig5.png", caption="../report/fig5.rst", category="Figures"
        ),
        pdf=f"{FIGURES_DIR}/fig5.pdf",
    log:
        f"{LOGS_DIR}/fig5.log",
    benchmark:
        f"{BENCH_DIR}/fig5.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="fig5",
        style=style("fig5"),
    script:
        "../scripts/figure.py"


rule fig6:
    input:
        fixed_end_stagger_stats=f"{TABLES_DIR}/fixed_end_stagger_stats.parquet",
        fixed_end_zdisk_stats=f"{TABLES_DIR}/fixed_end_zdisk_stats.parquet",
    output:
        png=report(
            f"{FIGURES_DIR}/fig6.png", caption="../report/fig6.rst", category="Figures"
        ),
        pdf=f"{FIGURES_DIR}/fig6.pdf",
    log:
        f"{LOGS_DIR}/fig6.log",
    benchmark:
        f"{BENCH_DIR}/fig6.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="fig6",
        style=style("fig6"),
    script:
        "../scripts/figure.py"


rule fig7:
    input:
        desmin_summary=f"{TABLES_DIR}/desmin_summary.parquet",
    output:
        png=report(
            f"{FIGURES_DIR}/fig7.png", caption="../report/fig7.rst", category="Figures"
        ),
        pdf=f"{FIGURES_DIR}/fig7.pdf",
    log:
        f"{LOGS_DIR}/fig7.log",
    benchmark:
        f"{BENCH_DIR}/fig7.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="fig7",
        style=style("fig7"),
    script:
        "../scripts/figure.py"


rule fig_length_tension:
    input:
        length_tension_stats=f"{TABLES_DIR}/length_tension_stats.parquet",
    output:
        png=report(
            f"{FIGURES_DIR}/length_tension.png",
            caption="../report/length_tension.rst",
            category="Figures",
        ),
        pdf=f"{FIGURES_DIR}/length_tension.pdf",
    log:
        f"{LOGS_DIR}/fig_length_tension.log",
    benchmark:
        f"{BENCH_DIR}/fig_length_tension.tsv"
    conda:
        "../envs/fiber.yaml"
    params:
        code=script_code("figure.py"),
        figure="length_tension",
        style=style("length_tension"),
    script:
        "../scripts/figure.py"
