"""fiber.studies.specs: run specifications, run_one and run_many."""

from __future__ import annotations

import pandas as pd
import pytest

import fiber
from fiber.model.params import DESMIN_FIELDS
from fiber.studies.batch import run_many
from fiber.studies.specs import RunSpec, run_one

SMALL = {"n_myofibrils": 3, "n_sarcomeres": 12}
FIXED = {"kind": "fixed-end", "activation_duration_s": 0.1}


def _builtin_only(value) -> bool:
    if isinstance(value, dict):
        return all(isinstance(k, str) and _builtin_only(v) for k, v in value.items())
    if isinstance(value, list):
        return all(_builtin_only(v) for v in value)
    return value is None or type(value) in (int, float, str, bool)


def test_minimal_spec_keeps_only_what_the_run_depends_on():
    full = fiber.Params(desmin_modulus_MPa=9.0).model_dump()
    null = RunSpec.create(protocol=FIXED, desmin="null", params=full)
    wt = RunSpec.create(protocol=FIXED, desmin="wt", placement="ecm", params=full)
    part = RunSpec.create(protocol=FIXED, desmin=0.5, placement="ecm", params=full)
    assert not DESMIN_FIELDS & set(null.params)
    assert wt.params["desmin_modulus_MPa"] == 9.0 and "placement_sd_links" not in wt.params
    assert "placement_sd_links" in part.params
    assert wt.placement == "random"  # placement is irrelevant at 100 %
    assert part.placement == "ecm"
    # changing a desmin parameter leaves the null spec unchanged
    other = RunSpec.create(protocol=FIXED, desmin="null", params={**full, "desmin_modulus_MPa": 1.0})
    assert other == null


def test_spec_round_trips_through_plain_builtins():
    spec = RunSpec.create(protocol=FIXED, desmin=0.25, placement="central", seed=3, params=SMALL,
                          labels={"study": "desmin"})
    data = spec.to_dict()
    assert _builtin_only(data)
    assert RunSpec.from_dict(data) == spec
    assert spec.protocol_obj() == fiber.FixedEnd(activation_duration_s=0.1)


@pytest.mark.parametrize("kwargs, field", [
    ({"params": {"n_sarcomeres": 1}}, "n_sarcomeres"),
    ({"params": {"no_such_field": 1}}, "no_such_field"),
    ({"protocol": {"kind": "fixed-end", "activation_duration_s": -1}}, "activation_duration_s"),
    ({"desmin": 1.5}, "fraction"),
    ({"seed": -1}, "seed"),
])
def test_bad_spec_names_the_field(kwargs, field):
    base = {"protocol": FIXED, "desmin": "wt", "seed": 0}
    with pytest.raises(fiber.ParameterError, match=field):
        RunSpec.create(**{**base, **kwargs})


def test_a_result_file_holds_everything_to_rerun_it_bit_for_bit(tmp_path):
    """A run file's metadata alone, as a RunSpec, gives the identical run (the workflow's contract)."""
    spec = RunSpec.create(protocol=FIXED, desmin=0.5, placement="ecm", seed=2, params=SMALL)
    path = run_one(spec).to_parquet(tmp_path / "r.parquet")
    meta = fiber.read_metadata(path)
    again = run_one(RunSpec.create(protocol=meta["protocol"], desmin=meta["desmin"]["fraction"],
                                   placement=meta["desmin"]["placement"], seed=meta["seed"],
                                   params=meta["params"], integrator=meta["integrator"]))
    back = fiber.read_result(path)
    for name in ("time_series", "stagger", "sl_trace", "sarcomeres"):
        pd.testing.assert_frame_equal(getattr(again, name), getattr(back, name), check_exact=True)
    assert again.summary["n_links"] == meta["summary"]["n_links"] > 0
    # and the spec's fields really reach the simulator: another seed or placement differs
    other = run_one(RunSpec.create(protocol=FIXED, desmin=0.5, placement="central", seed=2, params=SMALL))
    assert not other.sarcomeres["sl_final_um"].equals(back.sarcomeres["sl_final_um"])
    reseeded = run_one(RunSpec.create(protocol=FIXED, desmin=0.5, placement="ecm", seed=3, params=SMALL))
    assert not reseeded.sarcomeres["lambda_um"].equals(back.sarcomeres["lambda_um"])


def test_run_many_parallel_matches_run_one_and_returns_tables():
    specs = [RunSpec.create(protocol=FIXED, desmin=d, seed=s, params=SMALL)
             for d in ("wt", "null") for s in (1, 2)]
    specs += [RunSpec.create(protocol={"kind": "passive", "sl_end_um": 3.0}, desmin=d, seed=s, params=SMALL)
              for d in ("wt", "null") for s in (1, 2)]
    tables = run_many(specs, n_jobs=2, progress=False)
    stress = tables["fixed_end_stress"].set_index(["condition", "seed"])["fixed_end_stress_kPa"]
    assert len(stress) == 4
    direct = run_one(specs[1]).summary["fixed_end_stress_kPa"]
    assert stress.loc[("wt", 2)] == direct
    assert {"passive_stagger_stats", "fixed_end_stagger_stats", "fixed_end_zdisk_stats"} <= set(tables)
    assert set(tables["passive_stagger"]["condition"]) == {"wt", "null"}


def test_run_many_refuses_runs_of_mixed_code(monkeypatch):
    """A source edit while workers start would give runs of two models: refused, not tabulated."""
    from fiber.studies import batch
    from fiber.studies.paper import aggregate

    specs = [RunSpec.create(protocol=FIXED, desmin=d, seed=1, params=SMALL) for d in ("wt", "null")]
    real = batch._run_reduced
    calls = iter(["0123456789abcdef", None])

    def reduced(spec):
        out = real(spec)
        code = next(calls)
        if code:
            out["source_fingerprint"] = code  # as if made before an edit
        return out

    monkeypatch.setattr(batch, "_run_reduced", reduced)
    with pytest.raises(aggregate.MixedCodeError, match="0123456789abcdef"):
        run_many(specs, n_jobs=1, progress=False)
