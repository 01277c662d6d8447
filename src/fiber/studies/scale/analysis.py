"""Per-fiber statistics of the scale study and its verdicts on the Discussion's conjectures.

Each run contributes its summary scalars (read from the file's metadata). Per fiber the
statistics are those of the reproduction (:mod:`fiber.studies.paper.aggregate`): wild-type and null
fixed-end stress, the null deficit, the attenuation of every partial condition, passive and
fixed-end stagger, with Welch's tests. Seeds are common random numbers (the same seed is the
same fiber in every condition), so the deficit is also computed per seed.

The verdicts (S-1..S-3) judge the Discussion's claims on these numbers:
C1 the 3D bundle raises the desmin-mediated influence of the ECM (the 2D sheet is the
conservative case); C2 with a larger array, random desmin approaches desmin placed away from
the ECM; C3 at larger dimensions, the same result: more stagger and less stress for the null,
with the same dependence on desmin location.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from fiber.mesh import lattice_of
from fiber.model.params import Params
from fiber.run.result import read_metadata
from fiber.studies.paper.aggregate import attenuation
from fiber.studies.scale.study import ECM_LINKS, ScaleStudy
from fiber.studies.stats import ALPHA, NOT_JUDGED, condition_label, mean_sd, verdict, welch

ATTENUATION_COLUMNS = ["geometry", "n_myofibrils", "n_sarcomeres", "condition", "desmin_fraction", "placement",
                       "n", "mean_kPa", "attenuation", "attenuation_se", "p_vs_null", "p_vs_wt"]


def collect(paths: Sequence[str]) -> pd.DataFrame:
    """One row per run: fiber, protocol, condition, seed and the summary scalars."""
    rows = []
    for path in paths:
        meta = read_metadata(path)
        s, p, d = meta["summary"], meta["params"], meta["desmin"]
        rows.append(dict(
            path=str(path), geometry=p.get("geometry", "planar"), n_myofibrils=int(p["n_myofibrils"]),
            n_sarcomeres=int(p["n_sarcomeres"]), protocol=meta["protocol"]["kind"],
            condition=run_condition(d), desmin_fraction=float(d["fraction"]), placement=d["placement"],
            seed=int(meta["seed"]),
            stress_kPa=s.get("fixed_end_stress_kPa", math.nan),
            stress_myofibril_kPa=s.get("fixed_end_stress_myofibril_kPa", math.nan),
            stress_total_kPa=s.get("fixed_end_stress_total_kPa", math.nan),
            stagger_um=s["final_mean_stagger_um"], wall_s=s.get("wall_s", math.nan),
            source_fingerprint=s.get("source_fingerprint", "")))
    return pd.DataFrame(rows)


def run_condition(desmin: dict) -> str:
    """A run's condition from its desmin metadata: ``wt``, ``null``, ``0.1-ecm`` ... or
    :data:`ECM_LINKS` (the study's only condition placed ``nearest_ecm``)."""
    if desmin["placement"] == "nearest_ecm" and 0 < desmin["fraction"] < 1:
        return ECM_LINKS
    return condition_label(desmin["fraction"], desmin["placement"])


def geometry_of(geometry: str, n_myofibrils: int, base: Params | None = None) -> dict:
    """Descriptors of a fiber's cross-section: rows, how far its centre is from the ECM, and
    the share of myofibrils and of candidate links at the ECM."""
    params = (base or Params()).replace(geometry=geometry, n_myofibrils=n_myofibrils)
    lat = lattice_of(params)
    d = lat.row_distance[lat.myofibril_rows]
    return dict(n_rows=lat.nrow, max_ecm_distance=int(d.max()),
                mean_ecm_distance=float(d.mean()), myofibrils_at_ecm=float(np.mean(d == 1)),
                ecm_link_fraction=lat.ecm_pair_fraction)


def fiber_summary(runs: pd.DataFrame, base: Params | None = None) -> pd.DataFrame:
    """One row per fiber: stresses, deficit, staggers, Welch p-values, cross-section descriptors."""
    rows = []
    for (geo, R, N), g in runs.groupby(["geometry", "n_myofibrils", "n_sarcomeres"], sort=True):
        fe = g[g.protocol == "fixed-end"]
        pa = g[g.protocol == "passive"]
        wt = fe[fe.condition == "wt"].set_index("seed")
        null = fe[fe.condition == "null"].set_index("seed")
        row = dict(geometry=geo, n_myofibrils=int(R), n_sarcomeres=int(N), n_seeds=int(len(wt)),
                   **geometry_of(geo, int(R), base))
        for force in ("myofibril", "total"):
            col = f"stress_{force}_kPa"
            a, b = wt[col].to_numpy(float), null[col].to_numpy(float)
            common = wt.index.intersection(null.index)
            per_seed = 100 * (wt.loc[common, col] - null.loc[common, col]) / wt.loc[common, col]
            row[f"wt_{force}_kPa"], row[f"wt_{force}_sd_kPa"] = mean_sd(a)
            row[f"null_{force}_kPa"], row[f"null_{force}_sd_kPa"] = mean_sd(b)
            row[f"deficit_{force}_pct"] = 100 * (a.mean() - b.mean()) / a.mean() if a.size and b.size else math.nan
            row[f"deficit_{force}_se_pct"] = (float(per_seed.std(ddof=1) / math.sqrt(len(per_seed)))
                                              if len(per_seed) > 1 else math.nan)
            row[f"p_stress_{force}"] = welch(b, a)[2]
        for proto, frame in (("fixed_end", fe), ("passive", pa)):
            sw = frame.loc[frame.condition == "wt", "stagger_um"].to_numpy(float)
            sn = frame.loc[frame.condition == "null", "stagger_um"].to_numpy(float)
            row[f"{proto}_stagger_wt_um"], _ = mean_sd(sw)
            row[f"{proto}_stagger_null_um"], _ = mean_sd(sn)
            row[f"p_{proto}_stagger"] = welch(sn, sw)[2]
        rows.append(row)
    return pd.DataFrame(rows)


def attenuations(runs: pd.DataFrame, force: str = "myofibril") -> pd.DataFrame:
    """One row per fiber and partial condition: mean stress, attenuation of the null deficit
    and its standard error (delta method over the three means)."""
    col = f"stress_{force}_kPa"
    rows = []
    fe = runs[runs.protocol == "fixed-end"]
    for (geo, R, N), g in fe.groupby(["geometry", "n_myofibrils", "n_sarcomeres"], sort=True):
        wt = g.loc[g.condition == "wt", col].to_numpy(float)
        null = g.loc[g.condition == "null", col].to_numpy(float)
        if not wt.size or not null.size:
            continue
        m_wt, m_null = wt.mean(), null.mean()
        for cond, h in g[~g.condition.isin(["wt", "null"])].groupby("condition", sort=True):
            x = h[col].to_numpy(float)
            att = attenuation(x.mean(), m_null, m_wt)
            gap = m_wt - m_null
            var = [v.var(ddof=1) / v.size if v.size > 1 else math.nan for v in (x, null, wt)]
            se = math.sqrt(var[0] + (1 - att) ** 2 * var[1] + att ** 2 * var[2]) / abs(gap) if gap else math.nan
            rows.append(dict(geometry=geo, n_myofibrils=int(R), n_sarcomeres=int(N), condition=cond,
                             desmin_fraction=float(h.desmin_fraction.iloc[0]),
                             placement=("ecm_links" if cond == ECM_LINKS else h.placement.iloc[0]),
                             n=int(x.size), mean_kPa=float(x.mean()), attenuation=float(att),
                             attenuation_se=float(se), p_vs_null=welch(x, null)[2], p_vs_wt=welch(x, wt)[2]))
    return pd.DataFrame(rows, columns=ATTENUATION_COLUMNS)


# ------------------------------------------------------------------------- verdicts

def equal_distance_pairs(fibers: pd.DataFrame) -> list[tuple[pd.Series, pd.Series]]:
    """(planar, hexagonal) fibers whose centres are equally far from the ECM (in lattice steps)."""
    planar = fibers[fibers.geometry == "planar"]
    hexa = fibers[fibers.geometry == "hexagonal"]
    out = []
    for _, h in hexa.iterrows():
        match = planar[planar.max_ecm_distance == h.max_ecm_distance]
        if len(match):
            out.append((match.iloc[0], h))
    return out


def verdict_c1(fibers: pd.DataFrame, atts: pd.DataFrame) -> dict:
    """C1: at equal distance of the centre from the ECM, the bundle's null deficit and the share
    of it its ECM links alone restore exceed the sheet's."""
    pairs = equal_distance_pairs(fibers)
    if not pairs:
        return dict(claim="C1", verdict=NOT_JUDGED, evidence="no planar and hexagonal fibers "
                    "at equal distance from the ECM in this design")
    parts, lines = [], []
    for p, h in pairs:
        diff = h.deficit_myofibril_pct - p.deficit_myofibril_pct
        se = math.hypot(h.deficit_myofibril_se_pct, p.deficit_myofibril_se_pct)
        more = bool(diff > 2 * se)
        parts.append(more)
        line = (f"centre {int(h.max_ecm_distance)} steps from the ECM: null deficit hexagonal "
                f"{h.n_myofibrils} {h.deficit_myofibril_pct:.1f} +- {h.deficit_myofibril_se_pct:.1f} % vs "
                f"planar {p.n_myofibrils} {p.deficit_myofibril_pct:.1f} +- {p.deficit_myofibril_se_pct:.1f} %")
        ah = atts[(atts.geometry == "hexagonal") & (atts.n_myofibrils == h.n_myofibrils) & (atts.condition == ECM_LINKS)]
        ap = atts[(atts.geometry == "planar") & (atts.n_myofibrils == p.n_myofibrils) & (atts.condition == ECM_LINKS)]
        if len(ah) and len(ap):
            a_h, a_p = ah.attenuation.iloc[0], ap.attenuation.iloc[0]
            parts.append(bool(a_h > a_p))
            line += (f"; the ECM links alone restore {100 * a_h:.0f} % ({100 * ah.desmin_fraction.iloc[0]:.0f} % "
                     f"of the links) vs {100 * a_p:.0f} % ({100 * ap.desmin_fraction.iloc[0]:.0f} %)")
        lines.append(line)
    return dict(claim="C1", verdict=verdict(parts), evidence="; ".join(lines))


def verdict_c2(atts: pd.DataFrame, fractions: Sequence[float] = (0.01, 0.1)) -> dict:
    """C2: the gap between random and central (away from the ECM) attenuation narrows as the
    array grows, in each geometry (mean gap over the low fractions, smallest vs largest fiber)."""
    parts, lines = [], []
    for geo, g in atts.groupby("geometry", sort=False):
        gaps = {}
        for R, h in g.groupby("n_myofibrils"):
            vals = []
            for f in fractions:
                r = h[(h.placement == "random") & np.isclose(h.desmin_fraction, f)]
                c = h[(h.placement == "central") & np.isclose(h.desmin_fraction, f)]
                if len(r) and len(c):
                    vals.append(abs(r.attenuation.iloc[0] - c.attenuation.iloc[0]))
            if vals:
                gaps[int(R)] = float(np.mean(vals))
        if len(gaps) < 2:
            continue
        sizes = sorted(gaps)
        parts.append(gaps[sizes[-1]] < gaps[sizes[0]])
        lines.append(f"{geo}: |random - central| attenuation at "
                     + ", ".join(f"{100 * f:g}" for f in fractions) + " % desmin, mean "
                     + ", ".join(f"{100 * gaps[R]:.0f} % at {R}" for R in sizes))
    if not parts:
        return dict(claim="C2", verdict=NOT_JUDGED, evidence="fewer than two fibers per geometry")
    return dict(claim="C2", verdict=verdict(parts), evidence="; ".join(lines))


def _order(h: pd.DataFrame, f: float) -> str:
    sub = h[np.isclose(h.desmin_fraction, f) & h.placement.isin(["ecm", "random", "central"])]
    return " > ".join(sub.sort_values("attenuation", ascending=False).placement)


def verdict_c3(fibers: pd.DataFrame, atts: pd.DataFrame, reference: tuple[str, int] = ("planar", 10)) -> dict:
    """C3: in every fiber the null has less stress and more passive and fixed-end stagger
    (Welch p < 0.05), and at every fraction the placements rank as in the paper's
    10-myofibril sheet (or the smallest planar sheet of the design)."""
    direction, same, lines = [], [], []
    fractions = sorted(atts.loc[atts.condition != ECM_LINKS, "desmin_fraction"].unique())
    planar = fibers[fibers.geometry == "planar"]
    if len(planar) and not (planar.n_myofibrils == reference[1]).any():
        reference = ("planar", int(planar.n_myofibrils.min()))
    ref = atts[(atts.geometry == reference[0]) & (atts.n_myofibrils == reference[1])]
    for _, r in fibers.iterrows():
        ok = (r.null_myofibril_kPa < r.wt_myofibril_kPa and r.p_stress_myofibril < ALPHA
              and r.fixed_end_stagger_null_um > r.fixed_end_stagger_wt_um and r.p_fixed_end_stagger < ALPHA
              and (math.isnan(r.passive_stagger_null_um)
                   or (r.passive_stagger_null_um > r.passive_stagger_wt_um and r.p_passive_stagger < ALPHA)))
        direction.append(bool(ok))
        h = atts[(atts.geometry == r.geometry) & (atts.n_myofibrils == r.n_myofibrils)]
        orders = {f: _order(h, f) for f in fractions}
        if len(ref) and (r.geometry, r.n_myofibrils) != reference:
            same.append(all(orders[f] == _order(ref, f) for f in fractions))
        lines.append(f"{r.geometry} {r.n_myofibrils}: deficit {r.deficit_myofibril_pct:.1f} % (p = "
                     f"{r.p_stress_myofibril:.2g}), fixed-end stagger x{r.fixed_end_stagger_null_um / r.fixed_end_stagger_wt_um:.1f} "
                     f"(p = {r.p_fixed_end_stagger:.2g}); attenuation order at "
                     + ", ".join(f"{100 * f:g} %: {orders[f]}" for f in fractions))
    if len(ref):
        lines.append(f"reference {reference[0]} {reference[1]}: "
                     + ", ".join(f"{100 * f:g} %: {_order(ref, f)}" for f in fractions))
    if not direction:  # all([]) is True: no fiber judges nothing
        return dict(claim="C3", verdict=NOT_JUDGED, evidence="no fibers")
    if not all(direction):  # the direction failing anywhere decides, whatever the ranking
        outcome = "not supported" if not any(direction) else "mixed"
    elif not same:  # nothing to rank against the reference: the location part is not judged
        return dict(claim="C3", verdict=NOT_JUDGED, evidence="; ".join(lines)
                    + "; no fiber but the reference to compare the ranking with")
    else:
        outcome = "supported" if all(same) else "mixed"
    return dict(claim="C3", verdict=outcome, evidence="; ".join(lines))


def verdicts(fibers: pd.DataFrame, atts: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame([verdict_c1(fibers, atts), verdict_c2(atts), verdict_c3(fibers, atts)])


def analyse(study: ScaleStudy, large: bool = False) -> dict[str, pd.DataFrame]:
    """All tables of the study from its run files (which must exist); with ``large``, also
    the large fiber's wild type and null (``scale_large``)."""
    runs = collect(study.paths())
    fibers = fiber_summary(runs, study.base)
    atts = attenuations(runs)
    out = dict(scale_runs=runs, scale_fibers=fibers, scale_attenuation=atts,
               scale_verdicts=verdicts(fibers, atts))
    if large:
        big = collect(study.paths(large=True))
        out["scale_large_runs"] = big
        out["scale_large"] = fiber_summary(big, study.base)
    return out
