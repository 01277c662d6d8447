"""The eccentric study (fiber.studies.eccentric): its design, statistics, verdict rules and workflow."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from fiber.studies.eccentric import EccentricStudy
from fiber.studies.eccentric import analysis as ea
from fiber.studies.paper.design import DesignError

REPO = Path(__file__).resolve().parents[1]


def _config(**block) -> dict:
    c = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    c["eccentric_study"] = {"enabled": True, "n_myofibrils": 3, "n_sarcomeres": 20, "seeds": 2,
                            "protocol": {"n_contractions": 2, "damage_fraction": 0.5},
                            "strains": [0.1, 0.2], "speeds_L_per_s": [1.0, 2.0], "fractions": [0.1],
                            "placements": ["ecm", "random"], "damage_controls": [0.0], **block}
    return c


# ------------------------------------------------------------------ design
def test_study_registers_every_condition_and_seed():
    study = EccentricStudy(_config())
    batches = study.batches()
    # grid 2 strains x 2 speeds x (wt, null); content 1 x 2 placements (wt and null are grid
    # runs); controls (wt, null) at damage 0
    assert len(batches) == 8 + 2 + 2
    assert all(len(runs) == 2 for runs in batches.values())
    runs = study.runs()
    spec = runs["results/eccentric/runs/3x20/s0.1-v1-d0.5/0.1-ecm/seed2.parquet"]
    assert spec.seed == 2 and spec.desmin_fraction == 0.1 and spec.placement == "ecm"
    proto = spec.protocol_obj()
    assert (proto.strain, proto.speed_L_per_s, proto.damage_fraction, proto.n_contractions) == (0.1, 1.0, 0.5, 2)
    control = runs["results/eccentric/runs/3x20/s0.1-v1-d0/null/seed1.parquet"]
    assert control.protocol_obj().damage_fraction == 0.0 and control.desmin_fraction == 0.0
    fast = runs["results/eccentric/runs/3x20/s0.2-v2-d0.5/wt/seed1.parquet"]
    assert fast.protocol_obj().strain == 0.2 and fast.params["n_sarcomeres"] == 20


def test_disabled_study_has_no_runs():
    c = _config()
    c["eccentric_study"]["enabled"] = False
    assert EccentricStudy(c).runs() == {}


@pytest.mark.parametrize("block, key", [
    ({"protocol": {"strain": 2.0}}, "eccentric_study.protocol"),
    ({"protocol": {"sl_activation_um": 4.0}, "strains": [0.5]}, "eccentric_study.strains[0]"),
    ({"placements": ["nowhere"]}, "eccentric_study.placements[0]"),
    ({"fractions": [1.5]}, "eccentric_study.fractions[0]"),
    ({"fractions": [1.0]}, "eccentric_study.fractions[0]"),      # that is wild type
    ({"damage_controls": [-0.1]}, "eccentric_study.damage_controls[0]"),
    ({"n_myofibrils": 10 ** 7, "n_sarcomeres": 10 ** 4}, "eccentric_study.n_myofibrils"),
])
def test_bad_config_names_its_key(block, key):
    with pytest.raises(DesignError) as err:
        EccentricStudy(_config(**block))
    assert err.value.key == key


# ------------------------------------------------------------------ verdict rules
def _runs(decline: dict[str, list[float]], load: dict[str, list[float]] | None = None,
          cases=((0.1, 1.0),)) -> pd.DataFrame:
    rows = []
    for strain, speed in cases:
        for label, values in decline.items():
            fraction, placement = ((1.0, "random") if label == "wt" else (0.0, "random") if label == "null"
                                   else (float(label.split("-")[0]), label.split("-")[1]))
            for seed, v in enumerate(values, 1):
                rows.append(dict(case=f"s{strain:g}-v{speed:g}-d0.5", condition=label, desmin_fraction=fraction,
                                 placement=placement, strain=strain, speed_L_per_s=speed, damage_fraction=0.5,
                                 seed=seed, force_decline=v,
                                 ecm_link_load_first_nN=(load or {}).get(label, [0.0] * len(values))[seed - 1],
                                 **{k: 0.0 for k in ea.COMPARED if k not in ("force_decline", "ecm_link_load_first_nN")}))
    return pd.DataFrame(rows)


def _study(fractions, placements=("ecm",)):
    return EccentricStudy(_config(fractions=list(fractions), placements=list(placements), strains=[0.1],
                                  speeds_L_per_s=[1.0]))


def _noisy(mean, n=5):
    return list(mean + np.linspace(-0.01, 0.01, n))


def test_e1_needs_the_null_lower_in_every_case():
    cases = ((0.1, 1.0), (0.2, 1.0))
    study = _study([0.1])
    runs = _runs({"wt": _noisy(0.5), "null": _noisy(0.2), "0.1-ecm": _noisy(0.3)}, cases=cases)
    v = ea.verdicts(runs, ea.wt_null_tests(runs), study)
    e1 = v[(v.finding == "E-1") & (v.reading == "popping")].iloc[0]
    assert e1.verdict == "supported" and e1.cases == 2 and e1.cases_null_less == 2
    runs = _runs({"wt": _noisy(0.2), "null": _noisy(0.5), "0.1-ecm": _noisy(0.3)}, cases=cases)
    e1 = ea.verdicts(runs, ea.wt_null_tests(runs), study).iloc[0]
    assert e1.verdict == "not supported" and e1.cases_null_more == 2


@pytest.mark.parametrize("curve, verdict", [
    ({0.01: 0.3, 0.1: 0.45, 0.5: 0.5}, "supported"),       # steep at low content, then flat
    ({0.01: 0.11, 0.1: 0.15, 0.5: 0.35}, "mixed"),         # rising, but linearly
    ({0.01: 0.5, 0.1: 0.3, 0.5: 0.2}, "not supported"),    # falling with content
])
def test_e2_asks_for_a_rise_that_saturates(curve, verdict):
    study = _study(list(curve))
    decline = {"wt": _noisy(0.52 if verdict != "not supported" else 0.1), "null": _noisy(0.1 if verdict != "not supported" else 0.55)}
    decline.update({f"{f:g}-ecm": _noisy(m) for f, m in curve.items()})
    runs = _runs(decline)
    v = ea.verdicts(runs, ea.wt_null_tests(runs), study)
    e2 = v[(v.finding == "E-2") & (v.reading == "popping") & (v.placement == "ecm")].iloc[0]
    assert e2.verdict == verdict, e2.to_dict()


# ------------------------------------------------------------------ the workflow
@pytest.mark.slow
def test_eccentric_smoke_workflow(tmp_path):
    from test_workflow import _dry_jobs, _smoke_run

    repo = _smoke_run(tmp_path, "config/eccentric_smoke.yaml")
    page = (repo / "results/eccentric.md").read_text()
    for finding in ("E-1", "E-2"):
        assert f"| {finding} |" in page
    verdicts = pd.read_parquet(repo / "results/eccentric/tables/eccentric_verdicts.parquet")
    assert set(verdicts.verdict) <= {"supported", "mixed", "not supported"}
    assert len(verdicts) == 2 + 2 * 2  # E-1 per reading, E-2 per reading and placement
    contractions = pd.read_parquet(repo / "results/eccentric/tables/eccentric_contractions.parquet")
    assert sorted(contractions.contraction.unique()) == [1, 2]
    for fig in ("eccentric_contractions", "eccentric_content", "eccentric_grid", "eccentric_mechanism"):
        assert (repo / f"results/eccentric/figures/{fig}.png").stat().st_size > 10_000
    assert not (repo / "results/validation.md").exists()
    # nothing left to do, and an edit of the report reruns the page, no simulation
    report = repo / "src/fiber/studies/eccentric/report.py"
    report.write_text(report.read_text() + "\n# edited\n")
    rules = {r for r, _ in _dry_jobs(repo, "config/eccentric_smoke.yaml")}
    assert rules and not any(r.startswith("eccentric_simulate") for r in rules)


def _cases(per_case: dict[tuple[float, float], dict]) -> pd.DataFrame:
    """Synthetic runs with a different decline (and ECM-link load) in each strain x speed case:
    {(strain, speed): dict(decline=..., load=...)} as for :func:`_runs`."""
    return pd.concat([_runs(c["decline"], c.get("load"), cases=(case,)) for case, c in per_case.items()],
                     ignore_index=True)


@pytest.mark.parametrize("lower_in", [(0.1, 1.0), (0.2, 1.0)])
def test_e1_is_mixed_when_the_null_is_lower_in_one_case_of_two(lower_in):
    """Null lower in one strain case, not in the other, in either order: mixed, one case of two."""
    lower = {"wt": _noisy(0.5), "null": _noisy(0.2), "0.1-ecm": _noisy(0.3)}
    alike = {"wt": _noisy(0.5), "null": _noisy(0.5), "0.1-ecm": _noisy(0.5)}
    runs = _cases({case: dict(decline=lower if case == lower_in else alike)
                   for case in ((0.1, 1.0), (0.2, 1.0))})
    v = ea.verdicts(runs, ea.wt_null_tests(runs), _study([0.1]))
    e1 = v[(v.finding == "E-1") & (v.reading == "popping")].iloc[0]
    assert (e1.cases, e1.cases_null_less, e1.cases_null_more) == (2, 1, 0)
    assert e1.verdict == "mixed", e1.to_dict()
    # the values shown are those of the protocol's own case (strain 0.1, 1 L/s)
    assert e1.null == pytest.approx(0.2 if lower_in == (0.1, 1.0) else 0.5)


def test_costamere_reading_judges_the_ecm_link_load_not_the_force_decline():
    """The null more injured by force lost (popping: not supported) while it carries no ECM-link
    load (costamere: supported), and the load rising with content and saturating while the
    decline falls: each reading's verdicts and numbers come from its own outcome (M-22)."""
    curve = {0.01: 3.0, 0.1: 4.5, 0.5: 5.0}  # ECM-link load [nN]: steep, then flat
    decline = {"wt": _noisy(0.2), "null": _noisy(0.5),
               **{f"{f:g}-ecm": _noisy(0.5 - 0.3 * f) for f in curve}}
    load = {"wt": _noisy(5.2), "null": [0.0] * 5, **{f"{f:g}-ecm": _noisy(m) for f, m in curve.items()}}
    runs = _cases({case: dict(decline=decline, load=load) for case in ((0.1, 1.0), (0.2, 1.0))})
    v = ea.verdicts(runs, ea.wt_null_tests(runs), _study(list(curve)))
    e1 = v[v.finding == "E-1"].set_index("reading")
    assert e1.loc["popping", "verdict"] == "not supported" and e1.loc["popping", "cases_null_more"] == 2
    assert e1.loc["costamere", "outcome"] == "ecm_link_load_first_nN"
    assert e1.loc["costamere", "verdict"] == "supported" and e1.loc["costamere", "cases_null_less"] == 2
    assert (e1.loc["costamere", "wt"], e1.loc["costamere", "null"]) == (pytest.approx(5.2), 0.0)
    e2 = v[(v.finding == "E-2") & (v.placement == "ecm")].set_index("reading")
    assert e2.loc["popping", "verdict"] == "not supported"
    assert e2.loc["costamere", "verdict"] == "supported", e2.loc["costamere"].to_dict()
    assert e2.loc["costamere", "wt"] == pytest.approx(5.2) and e2.loc["costamere", "null"] == 0.0
