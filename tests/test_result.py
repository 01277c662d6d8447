"""Result files: round trip, metadata, atomic writes."""

import json

import pyarrow.parquet as pq
import pytest

import fiber

TINY = dict(n_myofibrils=3, n_sarcomeres=10)


@pytest.fixture(scope="module")
def result():
    return fiber.simulate(fiber.FixedEnd(activation_duration_s=0.2), fiber.Params(**TINY),
                          fiber.Desmin(fraction=0.5, placement="ecm"), seed=4)


def test_round_trip(result, tmp_path):
    path = result.to_parquet(tmp_path / "r.parquet")
    back = fiber.read_result(path)
    for name in ("time_series", "stagger", "sl_trace", "sarcomeres"):
        assert back.__getattribute__(name).equals(getattr(result, name)), name
    assert back.params == result.params and back.protocol == result.protocol
    assert back.desmin == result.desmin and back.seed == 4
    assert back.summary == result.summary


def test_metadata_carries_everything(result, tmp_path):
    path = result.to_parquet(tmp_path / "r.parquet")
    meta = json.loads(pq.read_schema(path).metadata[b"fiber"])
    assert meta["params"]["n_sarcomeres"] == 10
    assert meta["protocol"]["kind"] == "fixed-end"
    assert meta["desmin"] == {"fraction": 0.5, "placement": "ecm"}
    assert meta["seed"] == 4 and meta["version"] == fiber.__version__
    assert meta["summary"]["fixed_end_stress_kPa"] > 0


def test_failed_write_leaves_nothing(result, tmp_path, monkeypatch):
    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pq, "write_table", boom)
    with pytest.raises(KeyboardInterrupt):
        result.to_parquet(tmp_path / "r.parquet")
    assert list(tmp_path.iterdir()) == []
