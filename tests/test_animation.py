"""Node positions in the run file, and the animation drawn from them."""

import numpy as np
import pandas as pd
import pytest
from PIL import Image

import fiber
from fiber import cli
from fiber.run import animation
from fiber.studies.specs import RunSpec, run_one

SHORT = fiber.FixedEnd(activation_duration_s=0.2)
PLANAR = fiber.Params(n_myofibrils=4, n_sarcomeres=20)
HEXAGONAL = fiber.Params(geometry="hexagonal", n_myofibrils=7, n_sarcomeres=20)


@pytest.fixture(scope="module")
def planar_runs():
    return [fiber.simulate(SHORT, PLANAR, fiber.Desmin(fraction=f), seed=1, record_positions=True)
            for f in (1.0, 0.0)]


@pytest.fixture(scope="module")
def hexagonal_runs():
    return [fiber.simulate(SHORT, HEXAGONAL, fiber.Desmin(fraction=f), seed=1,
                           record_positions=True) for f in (1.0, 0.0)]


def _grid(result, t_s):
    """(nrow, N+1) positions at sample time ``t_s``."""
    at = result.positions[result.positions.t_s == t_s].sort_values(["row", "zdisk"])
    return at.x_um.to_numpy(np.float64).reshape(len(result.cross_section), -1)


@pytest.mark.parametrize("runs", ["planar_runs", "hexagonal_runs"])
def test_positions_reproduce_the_initial_and_final_sarcomere_lengths(runs, request):
    for result in request.getfixturevalue(runs):
        pos, cross = result.positions, result.cross_section
        assert pos.x_um.dtype == np.float32
        rows = cross[cross.kind == "myofibril"].sort_values("myofibril").row.to_numpy()
        sarc = result.sarcomeres.sort_values(["myofibril", "sarcomere"])
        n = result.params.n_sarcomeres
        for t_s, column in ((pos.t_s.min(), "sl_initial_um"), (pos.t_s.max(), "sl_final_um")):
            sl = np.diff(_grid(result, t_s)[rows], axis=1)
            # float32 positions: ~1e-5 um at these lengths
            np.testing.assert_allclose(sl, sarc[column].to_numpy().reshape(-1, n), atol=2e-4)
        # one sample per Z-disk stagger sample, every row, every Z-disk
        assert np.array_equal(np.unique(pos.t_s), np.unique(result.stagger.t_s))
        assert len(pos) == pos.t_s.nunique() * len(cross) * (n + 1)


def test_cross_section_is_the_lattice(hexagonal_runs):
    lattice = fiber.mesh.lattice_of(HEXAGONAL)
    cross = hexagonal_runs[0].cross_section
    assert cross.row.tolist() == list(range(lattice.nrow))
    assert (cross.kind[lattice.myofibril_rows] == "myofibril").all()
    assert (cross.kind[lattice.ecm_rows] == "ecm").all()
    assert (cross.myofibril[lattice.ecm_rows] == -1).all()
    np.testing.assert_array_equal(cross.y_um, lattice.y_um)
    np.testing.assert_array_equal(cross.z_um, lattice.z_um)


def test_no_positions_unless_asked():
    result = fiber.simulate(SHORT, fiber.Params(n_myofibrils=3, n_sarcomeres=10), seed=1)
    assert result.positions.empty and result.cross_section.empty
    assert RunSpec.create(protocol=SHORT).to_dict() == RunSpec.create(protocol=SHORT).model_dump(
        exclude={"record_positions"})
    assert "record_positions" not in RunSpec.create(protocol=SHORT).to_dict()
    assert RunSpec.create(protocol=SHORT, record_positions=True).to_dict()["record_positions"]


def test_run_spec_records_positions():
    spec = RunSpec.create(protocol=SHORT, params=dict(n_myofibrils=3, n_sarcomeres=10),
                          record_positions=True)
    assert RunSpec.from_dict(spec.to_dict()) == spec
    assert not run_one(spec).positions.empty


def test_positions_round_trip_through_parquet(planar_runs, tmp_path):
    result = planar_runs[1]
    back = fiber.read_result(result.to_parquet(tmp_path / "r.parquet"))
    # the file's union of tables orders the columns; the values are the same
    pd.testing.assert_frame_equal(back.positions[result.positions.columns], result.positions,
                                  check_dtype=False)
    assert back.positions.x_um.dtype == np.float32
    pd.testing.assert_frame_equal(back.cross_section[result.cross_section.columns],
                                  result.cross_section, check_dtype=False)
    assert back.stagger.equals(result.stagger) and back.sarcomeres.equals(result.sarcomeres)


def test_a_file_without_positions_reads_as_empty_tables(tmp_path):
    result = fiber.simulate(SHORT, fiber.Params(n_myofibrils=3, n_sarcomeres=10), seed=1)
    back = fiber.read_result(result.to_parquet(tmp_path / "r.parquet"))
    assert back.positions.empty and back.cross_section.empty
    assert back.time_series.equals(result.time_series)


@pytest.mark.parametrize("runs, options", [
    ("planar_runs", {}), ("planar_runs", {"zoom_ends": 5}), ("planar_runs", {"xlim_um": (0, 20)}),
    ("hexagonal_runs", {}), ("hexagonal_runs", {"rows": "all"})])
def test_animate_writes_one_frame_per_sample(runs, options, request, tmp_path):
    results = request.getfixturevalue(runs)
    out = animation.animate(results, tmp_path / "a.gif", fps=10, **options)
    assert out.stat().st_size > 0
    with Image.open(out) as gif:
        assert gif.n_frames == results[0].positions.t_s.nunique()
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]  # no temporary file left


def test_animate_refuses_an_unknown_suffix_before_drawing(planar_runs, tmp_path):
    with pytest.raises(ValueError, match=r"'\.avi'"):
        animation.animate(planar_runs, tmp_path / "a.avi")
    assert not list(tmp_path.iterdir())


def test_cli_animate_names_a_file_without_positions(planar_runs, tmp_path, capsys):
    with_positions = planar_runs[0].to_parquet(tmp_path / "wt.parquet")
    assert cli.main(["run", "fixed-end", "--myofibrils", "3", "--sarcomeres", "10",
                     "--protocol-param", "activation_duration_s=0.2", "--no-progress",
                     "--out", str(tmp_path / "plain.parquet")]) == 0
    capsys.readouterr()
    code = cli.main(["animate", str(with_positions), str(tmp_path / "plain.parquet"),
                     "--out", str(tmp_path / "a.gif")])
    err = capsys.readouterr().err
    assert code == 2
    assert "plain.parquet" in err and "--positions" in err and "Traceback" not in err
    assert not (tmp_path / "a.gif").exists()


def test_cli_run_positions_then_animate(tmp_path, capsys):
    run = tmp_path / "p.parquet"
    assert cli.main(["run", "fixed-end", "--myofibrils", "3", "--sarcomeres", "10",
                     "--protocol-param", "activation_duration_s=0.2", "--no-progress",
                     "--positions", "--out", str(run)]) == 0
    assert not fiber.read_result(run).positions.empty
    assert cli.main(["animate", str(run), "--out", str(tmp_path / "a.gif"),
                     "--zoom-ends", "3", "--fps", "4"]) == 0
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == fiber.read_result(run).positions.t_s.nunique()
