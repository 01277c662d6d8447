"""Node positions in the run file, and the animation drawn from them."""

import gc
import warnings
from pathlib import Path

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


@pytest.fixture
def drawn_panels(monkeypatch):
    """Animations drawn but not encoded (an empty file is written in their place): returns a
    function giving, per animation drawn so far, its figure size [in] and the position-axis
    limits [um] of its panels as {panel row: [limits of each run's panel]}."""
    figures = []

    class Recording(animation.mpl_animation.FuncAnimation):
        def __init__(self, fig, *args, **kwargs):
            figures.append(fig)
            super().__init__(fig, *args, **kwargs)

        def save(self, filename, *args, **kwargs):  # the frames are not what is tested here
            Path(filename).write_bytes(b"")

    monkeypatch.setattr(animation.mpl_animation, "FuncAnimation", Recording)

    def drawn():
        out = []
        for fig in figures:
            rows: dict[int, list] = {}
            for ax in fig.axes:
                spec = ax.get_subplotspec()
                if spec is not None and ax.get_label() != "<colorbar>":
                    rows.setdefault(spec.rowspan.start, []).append(ax.get_xlim())
            out.append((tuple(fig.get_size_inches()), rows))
        return out

    yield drawn
    figures.clear()
    with warnings.catch_warnings():  # collected here, not in a later test: never rendered
        warnings.simplefilter("ignore", UserWarning)
        gc.collect()


def _zdisk_range(results, zdisks):
    """(lowest, highest) position [um] of these Z-disks over every row, frame and run."""
    x = pd.concat([r.positions[r.positions.zdisk.isin(zdisks)].x_um for r in results])
    return float(x.min()), float(x.max())


def _assert_ends_shown(limits, results, n, margin=3):
    """Two panel rows: the first n sarcomeres of every row above, the last n below, each
    window holding its n sarcomeres at every frame and not the Z-disk ``margin`` further in
    at any (the windows span all frames, and the stretch moves every Z-disk)."""
    n_z = PLANAR.n_sarcomeres
    assert sorted(limits) == [0, 1] and all(len(v) == len(results) for v in limits.values())
    (lo, hi), (lo_last, hi_last) = limits[0][0], limits[1][0]
    first, last = _zdisk_range(results, range(n + 1)), _zdisk_range(results, range(n_z - n, n_z + 1))
    assert lo < first[0] and first[1] < hi < _zdisk_range(results, [n + margin])[0]
    assert _zdisk_range(results, [n_z - n - margin])[1] < lo_last < last[0] and last[1] < hi_last
    assert all(w == limits[0][0] for w in limits[0]) and all(w == limits[1][0] for w in limits[1])


@pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")  # not encoded
def test_animate_shows_the_window_asked_for(planar_runs, tmp_path, drawn_panels):
    """Default: one row of panels holding the whole fiber; xlim_um: exactly that range;
    zoom_ends = n: the first and the last n sarcomeres, one above the other."""
    for name, options in (("all", {}), ("x", {"xlim_um": (5.0, 15.0)}), ("ends", {"zoom_ends": 4})):
        assert animation.animate(planar_runs, tmp_path / f"{name}.gif", **options).exists()
    (size, whole), (_, xlim), (zoomed_size, ends) = drawn_panels()
    fiber_range = _zdisk_range(planar_runs, range(PLANAR.n_sarcomeres + 1))
    assert list(whole) == [0] and len(whole[0]) == 2
    assert all(lo < fiber_range[0] and fiber_range[1] < hi for lo, hi in whole[0])
    assert xlim == {0: [(5.0, 15.0), (5.0, 15.0)]}
    _assert_ends_shown(ends, planar_runs, 4)
    assert zoomed_size[1] > 1.5 * size[1]  # two rows of panels, each as tall as the one


@pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")  # not encoded
def test_cli_animate_passes_zoom_ends_and_xlim(planar_runs, tmp_path, drawn_panels):
    paths = [str(r.to_parquet(tmp_path / f"{k}.parquet")) for k, r in enumerate(planar_runs)]
    for name, options in (("x", ["--xlim", "2", "30"]), ("e", ["--zoom-ends", "3"]),
                          ("d", ["--zoom-ends"])):
        assert cli.main(["animate", *paths, "--out", str(tmp_path / f"{name}.gif"), *options]) == 0
    (_, xlim), (_, ends), (_, default_ends) = drawn_panels()
    assert xlim == {0: [(2.0, 30.0), (2.0, 30.0)]}
    _assert_ends_shown(ends, planar_runs, 3)
    _assert_ends_shown(default_ends, planar_runs, 10)  # --zoom-ends alone: 10 sarcomeres
