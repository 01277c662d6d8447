# Targets: every table and figure the config enables; the report collects the figures.


def all_targets():
    out = []
    if "reproduction" in TARGETS:
        out += reproduction_targets()
    if "global_sensitivity" in TARGETS:
        out += list(global_report_outputs().values())
    if "scale" in TARGETS or "scale_large" in TARGETS:
        out += ["results/scale.md"]
    if "scale_large" in TARGETS:
        out += [f"{SCALE_DIR}/tables/scale_large.csv"]
    if "eccentric" in TARGETS:
        out += ["results/eccentric.md"]
    return out


def reproduction_targets():
    out = [f"{FIGURES_DIR}/{f}.{ext}" for f in ("fig2",) for ext in ("png", "pdf")]
    out += table_outputs("passive_stagger_stats", "passive_zdisk_stats")
    out += table_outputs("fixed_end_stagger_stats", "fixed_end_zdisk_stats")
    out += table_outputs("fixed_end_stress", "fixed_end_force", "fixed_end_sl_trace")
    figs = ["fig3", "fig4", "fig5", "fig6"]
    if FRACTIONS and DESMIN_PLACEMENTS:
        figs.append("fig7")
        out += table_outputs("desmin_summary")
    if SENS_PARAMETERS:
        out += table_outputs("sensitivity") + [f"{TABLES_DIR}/table1.md"]
    if LENGTH_TENSION_POINTS:
        out += table_outputs("length_tension")
    if LENGTH_TENSION_POINTS:
        figs.append("length_tension")
    if MESH_SCALES:
        out += table_outputs("mesh_check")
    out += [f"{FIGURES_DIR}/{f}.{ext}" for f in figs for ext in ("png", "pdf")]
    out += ["results/validation.md", f"{TABLES_DIR}/validation.csv"]
    return out
