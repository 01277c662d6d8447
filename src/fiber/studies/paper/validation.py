"""Validation report: each finding of the paper against this model, with a verdict.

:func:`findings` reads the aggregate tables of :mod:`fiber.studies.paper.aggregate` (as the workflow writes
them under ``results/tables/``) and returns one row per check: finding, what the paper
reports, this model's value (mean +- SD over seeds where it is a statistic), the tolerance
and a verdict (``pass``, ``fail``, ``not run``). Findings about fixed-end stress are reported
under both stress definitions (M-13). :func:`to_markdown` renders the table.
Tolerances are those of the fidelity issue; the report states them rather than hides them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from fiber.model.constitutive import ecm_modulus_MPa, passive_tension
from fiber.model.parameter_sets.meyer2010 import PLAUSIBLE_READINGS
from fiber.model.params import Params
from fiber.model.protocols import FixedEnd
from fiber.studies.paper import aggregate
from fiber.studies.stats import ALPHA, mean_sd, welch

STRESS_COLUMNS = {"myofibril": "fixed_end_stress_myofibril_kPa", "total": "fixed_end_stress_total_kPa"}


def _pm(x: np.ndarray, unit: str = "", digits: int = 3) -> str:
    x = np.asarray(x, float)
    if x.size == 0:
        return "n/a"
    mean, sd = mean_sd(x)
    spread = f" +- {sd:.{digits}g}" if x.size > 1 else ""
    return f"{mean:.{digits}g}{spread}{unit} (n = {x.size})"


def _row(fid: str, finding: str, paper: str, model: str, tolerance: str, ok: bool | None) -> dict:
    verdict = "not run" if ok is None else ("pass" if ok else "fail")
    return dict(id=fid, finding=finding, paper=paper, model=model, tolerance=tolerance, verdict=verdict)


def _not_run(fid: str, finding: str, paper: str, tolerance: str, why: str) -> dict:
    return _row(fid, finding, paper, f"not run ({why})", tolerance, None)


def _desmin_findings(stress: pd.DataFrame, force: str) -> list[dict]:
    col = STRESS_COLUMNS[force]
    tag = f" [{force} force]"
    base = stress[stress["study"].isin(["fixed-end", "desmin"])]
    wt = base.loc[base["condition"] == "wt"].set_index("seed")[col]
    null = base.loc[base["condition"] == "null"].set_index("seed")[col]
    rows = []
    if wt.empty or null.empty:
        return [_not_run("1" + tag, "null fixed-end stress below wild type", "~20 %", "10-30 %",
                         "no wild-type/null fixed-end runs")]
    paired = wt.index.intersection(null.index)
    deficit = 100 * (1 - null[paired] / wt[paired])
    _, _, p = welch(null.to_numpy(), wt.to_numpy())
    rows.append(_row("1" + tag, "desmin-null fixed-end stress below wild type", "~20 % (experiments 10-20 %)",
                     f"{_pm(deficit, ' %')}; Welch p = {p:.2g}", "10-30 %",
                     10 <= deficit.mean() <= 30))
    # Findings 2-4 and 12 are about restoring the deficit: without a significant one there is
    # nothing to restore and an attenuation (a ratio to a gap within the noise) reproduces
    # nothing, so those findings fail whatever their attenuations say.
    gap = p <= ALPHA
    note = "" if gap else (" (the wild-type/null gap itself is not significant: no deficit to "
                           "restore, so these attenuations are noise and the finding fails)")
    if "desmin" not in set(stress["study"]):
        return rows + [_not_run("2-4" + tag, "partial desmin (Fig 7)", "see paper", "", "desmin study disabled")]
    summ = aggregate.desmin_summary(stress, value=col)

    rows_by = {(r.placement, round(r.desmin_fraction, 6)): r for r in summ.itertuples()}

    def att(pl: str, f: float) -> float:
        """Attenuation of the null deficit in percent (nan when the condition was not run)."""
        r = rows_by.get((pl, round(f, 6)))
        return math.nan if r is None else 100 * r.attenuation

    def p_vs(pl: str, f: float, ref: str) -> float:
        r = rows_by.get((pl, round(f, 6)))
        return math.nan if r is None else getattr(r, f"p_vs_{ref}")

    def fmt(pl: str, f: float) -> str:
        if (pl, round(f, 6)) not in rows_by:
            return "n/a"
        return f"{att(pl, f):.0f} % (p vs null {p_vs(pl, f, 'null'):.2g}, vs wt {p_vs(pl, f, 'wt'):.2g})"

    ecm, rnd, cen = att("ecm", 0.01), att("random", 0.01), att("central", 0.01)
    rows.append(_row("2" + tag, "1 % desmin restores the deficit: ECM > random > central",
                     "ECM ~40 %, random ~10 %, central ~0 (n.s.)",
                     f"ECM {fmt('ecm', 0.01)}; random {fmt('random', 0.01)}; central {fmt('central', 0.01)}"
                     + note,
                     "ECM 25-55 %, random 0-25 %, central < 10 % and p > 0.05 vs null; ordering",
                     bool(gap and 25 <= ecm <= 55 and 0 <= rnd <= 25 and cen < 10
                          and p_vs("central", 0.01, "null") > ALPHA and ecm > rnd > cen)))
    e50, r50, c50 = att("ecm", 0.5), att("random", 0.5), att("central", 0.5)
    rows.append(_row("3" + tag, "50 % desmin: ECM ~97 %, random ~88 %; central only at 90 %",
                     "ECM 97 %, random 88 %, central reaches that level at 90 %",
                     f"ECM {fmt('ecm', 0.5)}; random {fmt('random', 0.5)}; central {fmt('central', 0.5)}; "
                     f"central at 90 % {fmt('central', 0.9)}" + note,
                     "ECM >= 90 %, random 75-97 %, central at 50 % below random, at 90 % >= 75 %",
                     bool(gap and e50 >= 90 and 75 <= r50 <= 97 and c50 < r50
                          and att("central", 0.9) >= 75)))
    ok = gap and p_vs("ecm", 0.9, "wt") > ALPHA and p_vs("random", 0.9, "wt") > ALPHA
    rows.append(_row("4" + tag, "90 % desmin (ECM, random) not different from wild type",
                     "not significant", f"ECM {fmt('ecm', 0.9)}; random {fmt('random', 0.9)}" + note,
                     "Welch p > 0.05 vs wild type", bool(ok)))
    rows.append(_interface_finding(summ, tag, note, gap))
    return rows


def _interface_finding(summ: pd.DataFrame, tag: str, note: str, gap: bool) -> dict:
    """Finding 12 (Discussion): the links at the ECM interfaces, exactly, restore nearly all."""
    fid, text = "12" + tag, "the ECM-interface links alone (~20 % desmin) restore nearly all of the deficit"
    paper = "stress rises steeply until all ECM-interface links are present (~20 %), then levels off"
    tol = "attenuation >= 75 %"
    part = summ[(summ["placement"] == "nearest_ecm") & summ["desmin_fraction"].between(0, 1, inclusive="neither")]
    if part.empty:
        return _not_run(fid, text, paper, tol, "no run with exactly the ECM-interface links "
                        "(desmin_study.ecm_interfaces)")
    r = part.iloc[0]
    att = 100 * r["attenuation"]
    return _row(fid, text, paper, f"{att:.0f} % with the {r['desmin_percent']:.1f} % of links at the "
                f"ECM interfaces (p vs null {r['p_vs_null']:.2g}, vs wt {r['p_vs_wt']:.2g})" + note,
                tol, bool(gap and att >= 75))


def _ends_and_middle(stats: pd.DataFrame, mean_col: str) -> tuple[bool, str]:
    z = stats.sort_values("zdisk")
    values = z[mean_col].to_numpy(float)
    n = len(values) - 1
    peak = int(z["zdisk"].iloc[int(np.argmax(values))])
    ends = max(values[0], values[-1]) / values.max()
    return (ends < 0.1 and 0.2 * n <= peak <= 0.8 * n,
            f"ends at {100 * ends:.1f} % of the maximum, maximum at Z-disk {peak} of {n}")


def validate(tables: dict[str, pd.DataFrame], passive_metadata: list[dict]) -> tuple[pd.DataFrame, str]:
    """The findings table and the page (``results/validation.md``) from the aggregate tables
    and the metadata of the passive runs (:func:`fiber.read_metadata`), which give the runs
    table and the parameter set the page lists."""
    tables = dict(tables)
    tables["runs"] = pd.DataFrame([aggregate.run_row({}, m) for m in passive_metadata])
    report = findings(tables)
    params = passive_metadata[0]["params"] if passive_metadata else None
    return report, to_markdown(report, params=params)


def findings(tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """One row per check of the paper's findings (ids follow the fidelity issue)."""
    rows: list[dict] = []
    stress = tables.get("fixed_end_stress")
    for force in STRESS_COLUMNS:
        if stress is None or stress.empty:
            rows.append(_not_run(f"1-4 [{force} force]", "fixed-end stress findings", "", "", "no runs"))
        else:
            rows += _desmin_findings(stress, force)

    ps = tables.get("passive_stagger_stats")
    runs = tables.get("runs", pd.DataFrame())
    if ps is None or ps.empty:
        rows.append(_not_run("5", "passive stagger null > wild type", "", "", "no passive runs"))
    else:
        late = ps[ps["mean_sl_um"] > 3.0]
        above = bool(((late["mean_null"] > late["mean_wt"]) & late["significant"]).all())
        order = ps.sort_values("mean_sl_um")
        rising = all(np.all(np.diff(order[c].to_numpy()) > -1e-12) for c in ("mean_null", "mean_wt"))
        half = len(order) // 2
        convex = all((order[c].iloc[-1] - order[c].iloc[half]) > (order[c].iloc[half] - order[c].iloc[0])
                     for c in ("mean_null", "mean_wt"))
        top = float(order[["mean_null", "mean_wt"]].to_numpy().max())
        rows.append(_row("5a", "passive: null stagger significantly above wild type at every SL > 3 um",
                         "significant at all SL > 3 um",
                         f"{int(((late['mean_null'] > late['mean_wt']) & late['significant']).sum())} of "
                         f"{len(late)} SL points; max Welch p = {late['p_value'].max():.2g}",
                         "all points null > wt with p < 0.05", above))
        rows.append(_row("5b", "passive: both staggers rise nonlinearly with strain, within 0-0.5 um",
                         "0-0.5 um, increasing nonlinearly",
                         f"monotone: {rising}; steeper second half: {convex}; largest mean {top:.3f} um",
                         "monotone, convex, max <= 0.5 um", rising and convex and top <= 0.5))
        cv = runs.loc[runs.get("study", pd.Series(dtype=str)) == "passive", "final_sl_cv"].to_numpy(float)
        rows.append(_row("5c", "passive: SL variation after stretch to 5 um", "~1 %",
                         _pm(100 * cv, " %"), "0.5-2 %", bool(cv.size and 0.5 <= 100 * cv.mean() <= 2)))

    for fid, key, what in (("6a", "passive_zdisk_stats", "passive at 5 um (Fig 4B)"),
                           ("6b", "fixed_end_zdisk_stats", "fixed-end at 2.5 s (Fig 6B)")):
        st = tables.get(key)
        if st is None or st.empty:
            rows.append(_not_run(fid, f"stagger ~0 at the fiber ends, largest mid-fiber, {what}", "", "", "no runs"))
            continue
        parts = [_ends_and_middle(st, f"mean_{c}") for c in ("null", "wt")]
        rows.append(_row(fid, f"stagger ~0 at the fiber ends, largest mid-fiber, {what}",
                         "near zero at the tendons, maximum mid-fiber",
                         f"null: {parts[0][1]}; wild type: {parts[1][1]}",
                         "ends < 10 % of maximum, maximum in the middle 60 %", parts[0][0] and parts[1][0]))

    rows += _fixed_end_sl_findings(tables.get("fixed_end_sarcomeres"))
    fs = tables.get("fixed_end_stagger_stats")
    if fs is None or fs.empty:
        rows.append(_not_run("8", "fixed-end stagger null > wild type", "", "", "no runs"))
    else:
        act = fs[fs["t_activation_s"] > 0].sort_values("t_activation_s")
        above = bool(((act["mean_null"] > act["mean_wt"]) & act["significant"]).all())
        rising = bool(act["mean_null"].iloc[-1] > act["mean_null"].iloc[0])
        rows.append(_row("8", "fixed-end stagger null > wild type at all times, increasing in time",
                         "significant at all time points, increasing",
                         f"{int(((act['mean_null'] > act['mean_wt']) & act['significant']).sum())} of "
                         f"{len(act)} time points; null {act['mean_null'].iloc[0]:.3g} -> "
                         f"{act['mean_null'].iloc[-1]:.3g} um, wild type {act['mean_wt'].iloc[0]:.3g} -> "
                         f"{act['mean_wt'].iloc[-1]:.3g} um", "all p < 0.05, null rising", above and rising))

    rows += _sensitivity_findings(tables.get("sensitivity"))
    rows.append(_length_tension_finding(tables.get("length_tension_stats")))
    rows.append(_mesh_finding(tables.get("mesh_check")))
    return pd.DataFrame(rows)


def _fixed_end_sl_findings(sar: pd.DataFrame | None) -> list[dict]:
    if sar is None or sar.empty:
        return [_not_run("7", "fixed-end: end sarcomeres shorten, centre lengthens", "", "", "no runs")]
    n = int(sar["sarcomere"].max())
    ends = sar[sar["sarcomere"].isin([1, n])]
    centre = sar[sar["sarcomere"].isin([n // 2, n // 2 + 1])]
    d_end = (ends["sl_final_um"] - ends["sl_activation_um"]).to_numpy()
    d_mid = centre.groupby(["condition", "seed"]).apply(
        lambda g: (g["sl_final_um"] - g["sl_activation_um"]).mean(), include_groups=False).to_numpy()
    end_final = ends.groupby(["condition", "seed"])["sl_final_um"].mean()
    wt = end_final.xs("wt", level="condition").to_numpy() if "wt" in end_final.index.get_level_values(0) else []
    null = end_final.xs("null", level="condition").to_numpy() if "null" in end_final.index.get_level_values(0) else []
    ok_shape = bool((d_end < 0).all() and (d_mid > 0).mean() >= 0.9)
    rows = [_row("7a", "fixed-end: end sarcomeres shorten, centre sarcomeres lengthen (Fig 5)",
                 "ends shorten rapidly, centre lengthens slowly",
                 f"end sarcomeres {_pm(d_end, ' um')}; centre {_pm(d_mid, ' um')}",
                 "every end sarcomere shortens, centre lengthens in >= 90 % of runs", ok_shape)]
    if len(wt) and len(null):
        _, _, p = welch(np.asarray(null), np.asarray(wt))
        rows.append(_row("7b", "fixed-end: null end sarcomeres end shorter than wild type",
                         "null shorter (Fig 5B vs 5A)",
                         f"null {_pm(null, ' um')}, wild type {_pm(wt, ' um')}; Welch p = {p:.2g}",
                         "null mean < wild-type mean", bool(np.mean(null) < np.mean(wt))))
    return rows


def _sensitivity_findings(table: pd.DataFrame | None) -> list[dict]:
    if table is None or table.empty:
        return [_not_run("9", "Table 1 sensitivities", "", "", "sensitivity study disabled")]
    s = table.set_index("parameter")["sensitivity_percent"]
    groups: list[tuple[str, list[str], Callable[[float], bool], str]] = [
        ("9a", ["myofibril_diameter_um", "max_contractile_stress_kPa", "n_myofibrils"],
         lambda v: 5 <= v <= 11, "5-11 % each"),
        ("9b", ["lt_base_width"], lambda v: 2 <= v <= 7, "2-7 %"),
        ("9c", ["ecm_stress_at_slmax_kPa", "endomysium_thickness_um"], lambda v: 0.5 <= v <= 4, "0.5-4 % each"),
    ]
    rows = []
    named = set()
    for fid, names, test, tol in groups:
        present = [n for n in names if n in s.index]
        named |= set(names)
        paper = table.set_index("parameter")["paper_sensitivity_percent"]
        rows.append(_row(fid, "Table 1 sensitivity: " + ", ".join(names),
                         "; ".join(f"{n} {paper[n]:.1f} %" for n in present),
                         "; ".join(f"{n} {s[n]:.2f} %" for n in present), tol,
                         bool(present) and all(test(s[n]) for n in present)))
    others = s[[n for n in s.index if n not in named]]
    rows.append(_row("9d", "Table 1 sensitivity: all other parameters small", "<= 1.0 %",
                     f"largest {others.idxmax()} {others.max():.2f} %" if len(others) else "n/a",
                     "<= 1.5 % each", bool(len(others)) and bool((others <= 1.5).all())))
    return rows


def _length_tension_finding(st: pd.DataFrame | None) -> dict:
    fid, text = "10", "activated on the plateau or ascending limb: little or no wild-type/null difference"
    if st is None or st.empty:
        return _not_run(fid, text, "", "", "length-tension sweep disabled")
    low = st[st["sl_activation_um"] <= 2.45 + 1e-9]
    if low.empty:
        return _not_run(fid, text, "", "", "no activation SL <= 2.45 um")
    worst = float(low["deficit_percent"].abs().max())
    detail = "; ".join(f"{r.sl_activation_um:g} um: {r.deficit_percent:.2f} % (p {r.p_value:.2g})"
                       for r in st.sort_values("sl_activation_um").itertuples())
    return _row(fid, text, "little to no difference (Discussion)", detail,
                "|deficit| <= 2 % at every SL <= 2.45 um", worst <= 2.0)


def _mesh_finding(mc: pd.DataFrame | None) -> dict:
    fid, text = "11", "at 0.5x and 2x the mesh: the same qualitative effects"
    if mc is None or mc.empty or set(mc["mesh_scale"]) <= {1.0}:
        return _not_run(fid, text, "same qualitative effects", "", "mesh check disabled")
    parts, ok = [], True
    for scale, g in mc.groupby("mesh_scale"):
        g = g.set_index("condition")
        if not {"wt", "null"} <= set(g.index):
            continue
        deficit = 100 * (1 - g.loc["null", "stress_mean_kPa"] / g.loc["wt", "stress_mean_kPa"])
        more = g.loc["null", "stagger_mean_um"] > g.loc["wt", "stagger_mean_um"]
        ok &= bool(more and deficit > 0)
        parts.append(f"{scale:g}x: deficit {deficit:.2f} %, stagger null/wt "
                     f"{g.loc['null', 'stagger_mean_um'] / g.loc['wt', 'stagger_mean_um']:.1f}")
    return _row(fid, text, "same qualitative effects", "; ".join(parts),
                "null stagger > wild type and deficit > 0 at every scale", ok)


@dataclass(frozen=True)
class Choice:
    """A calibrated reading of the parameter set and the range the literature makes plausible
    (``low``, ``high`` and ``basis`` from ``meyer2010.PLAUSIBLE_READINGS[name]``)."""

    quantity: str
    unit: str
    value: Callable[[Params], float]
    name: str    # identifier as a factor of the global study (fiber.studies.global_sensitivity, G-1)
    field: str   # the Params field the reading is proportional to, through which it is set

    @property
    def low(self) -> float:
        return PLAUSIBLE_READINGS[self.name][0]

    @property
    def high(self) -> float:
        return PLAUSIBLE_READINGS[self.name][1]

    @property
    def basis(self) -> str:
        return PLAUSIBLE_READINGS[self.name][2]


ACTIVATION_SL_UM = FixedEnd().sl_activation_um  # the paper's fixed-end activation length


CHOICES: tuple[Choice, ...] = (
    Choice("ECM modulus at SL 3 um (M-7)", "MPa", lambda p: ecm_modulus_MPa(ACTIVATION_SL_UM, p),
           "ecm_modulus_at_3um_MPa", "ecm_stress_at_slmax_kPa"),
    Choice("myofibril passive stress at SL 3 um (M-5)", "kPa",
           lambda p: passive_tension(ACTIVATION_SL_UM, p.passive_stress_at_m_kPa, p.passive_m_um,
                                     p.passive_lambda_um)[0],
           "passive_stress_at_3um_kPa", "passive_stress_at_m_kPa"),
    Choice("SE extension at P0 (M-4)", "nm", lambda p: 1e3 * p.se_extension_at_p0_um,
           "se_extension_at_p0_nm", "se_extension_at_p0_um"),
    Choice("desmin spring constant (M-10)", "nN/um", lambda p: p.derived().k_desmin_nN_per_um,
           "desmin_spring_nN_per_um", "desmin_modulus_MPa"),
)


def _as_params(params: Params | dict[str, Any]) -> Params:
    return params if isinstance(params, Params) else Params.create(**params)


def parameter_choices(params: Params | dict[str, Any]) -> pd.DataFrame:
    """The calibrated readings of ``params``, each against its plausible range."""
    p = _as_params(params)
    rows = []
    for c in CHOICES:
        v = c.value(p)
        rows.append(dict(quantity=c.quantity, value=v, unit=c.unit, plausible=f"{c.low:g}-{c.high:g}",
                         within=bool(c.low <= v <= c.high), basis=c.basis))
    return pd.DataFrame(rows)


def to_markdown(report: pd.DataFrame, title: str = "Validation against Meyer et al. (2010)",
                params: Params | dict[str, Any] | None = None) -> str:
    counts = report["verdict"].value_counts()
    lines = [f"# {title}", "",
             f"{counts.get('pass', 0)} pass, {counts.get('fail', 0)} fail, "
             f"{counts.get('not run', 0)} not run. Statistics: mean +- SD over seeds, Welch's t-test "
             f"(alpha {ALPHA:g}). Stress findings are given for the myofibril tendon force (the paper's "
             "definition, M-13) and for the total grip force. The paper's stress must be "
             "the myofibril force: desmin forces are internal to the mesh, so the total grip force "
             "hardly depends on desmin, and the myofibril deficit is load that the myofibril tendons "
             "take over from the ECM rows when desmin tethers them (docs/explanation/evidence/calibration.md).", "",
             "| id | finding | paper | this model | tolerance | verdict |", "|---|---|---|---|---|---|"]
    for r in report.itertuples(index=False):
        verdict = {"pass": "**pass**", "fail": "**FAIL**"}.get(r.verdict, r.verdict)
        cells = [str(c).replace("|", "/") for c in (r.id, r.finding, r.paper, r.model, r.tolerance)]
        lines.append("| " + " | ".join(cells) + f" | {verdict} |")
    if params is not None:
        p = _as_params(params)
        lines += ["", "## Parameter set", "",
                  f"All runs use one parameter set (ECM law `{p.ecm_model}`, myofibril section "
                  f"`{p.myofibril_section}`, stress from the `{p.stress_force}` force; docs/reference/model/). "
                  "Readings the paper leaves open, each against the range the literature makes "
                  "plausible:", "",
                  "| quantity | value | plausible | within | basis |", "|---|---|---|---|---|"]
        for r in parameter_choices(p).itertuples(index=False):
            within = "yes" if r.within else "**NO: outside the plausible range**"
            lines.append(f"| {r.quantity} | {r.value:.3g} {r.unit} | {r.plausible} {r.unit} | {within} "
                         f"| {r.basis} |")
    return "\n".join(lines) + "\n"
