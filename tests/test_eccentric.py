"""The lengthening-contraction protocol (fiber.Eccentric), its relaxation and damage law."""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from invariants import assert_force_balance

import fiber
from fiber.mesh import build
from fiber.model.protocols import Eccentric, Phase, phases
from fiber.numerics.kernels import activation, drive
from fiber.numerics.solvers import PartitionedIntegrator, make_integrator
from fiber.run import observables as obs
from fiber.run.contractions import ContractionLog

TINY = dict(n_contractions=3, isometric_s=0.1, relax_s=0.1, hold_s=0.05)  # default 4 s rests


@pytest.fixture(scope="module")
def params():
    return fiber.Params(n_myofibrils=3, n_sarcomeres=20)


@pytest.fixture(scope="module")
def off_and_on(params):
    """The same fiber through three contractions with the damage law off and on."""
    off = fiber.simulate(Eccentric(**TINY, strain=0.2), params, fiber.Desmin(), seed=3)
    on = fiber.simulate(Eccentric(**TINY, strain=0.2, damage_fraction=0.5), params, fiber.Desmin(), seed=3)
    return off, on


# ------------------------------------------------------------------ protocol and phases
@pytest.mark.parametrize("field, value, words", [
    ("strain", 0.7, "strain"), ("speed_L_per_s", 0.0, "speed_L_per_s"),
    ("n_contractions", 0, "n_contractions"), ("damage_fraction", 1.5, "damage_fraction"),
    ("sl_activation_um", 2.0, "sl_activation_um"), ("rest_s", -1.0, "rest_s"),
])
def test_bad_fields_are_named(field, value, words):
    with pytest.raises(fiber.ParameterError, match=words):
        Eccentric.create(**{field: value})


def test_stretched_fiber_must_stay_below_6_um():
    with pytest.raises(fiber.ParameterError, match="below a mean SL of 6"):
        Eccentric.create(sl_activation_um=4.0, strain=0.5)


def test_phases_lengthen_by_the_strain_and_return():
    p = Eccentric(n_contractions=2, strain=0.2, speed_L_per_s=0.5)
    plan = phases(p, 100, 2.2)
    names = [(ph.contraction, ph.name) for ph in plan]
    assert names == [(0, "stretch"), (0, "rest"),
                     (1, "isometric"), (1, "lengthening"), (1, "hold"), (1, "relax"), (1, "return"), (1, "rest"),
                     (2, "isometric"), (2, "lengthening"), (2, "hold"), (2, "relax"), (2, "return")]
    travel = {ph.name: ph.duration_s * (ph.grip_velocity_um_per_s[1] - ph.grip_velocity_um_per_s[0])
              for ph in plan if ph.contraction == 1}
    assert travel["lengthening"] == pytest.approx(0.2 * 100 * 2.45)   # um of grip travel
    assert travel["return"] == pytest.approx(-travel["lengthening"])
    assert plan[3].duration_s == pytest.approx(0.2 / 0.5)            # strain / speed
    assert [ph.stimulation for ph in plan[2:8]] == ["start", "keep", "keep", "end", "off", "off"]


def test_relaxation_is_exponential_after_stimulation_ends():
    p0, tau, tau_r = 100.0, 0.005, 0.02
    assert drive(0.3, math.nan, math.nan, p0, tau, tau_r) == 0.0
    assert drive(0.3, 0.1, math.nan, p0, tau, tau_r) == activation(0.3 - 0.1, p0, tau)
    at_off = activation(0.4, p0, tau)
    assert drive(0.5, 0.1, 0.5, p0, tau, tau_r) == pytest.approx(at_off)
    assert drive(0.54, 0.1, 0.5, p0, tau, tau_r) == pytest.approx(at_off * math.exp(-2.0))


# ------------------------------------------------------------------ invariants
def _start(params, fraction, seed=0):
    mask = fiber.Desmin(fraction=fraction).mask(params.n_myofibrils, params.n_sarcomeres, 200.0,
                                                np.random.default_rng(seed))
    mesh, init = build(params, mask, 2.45, np.random.default_rng(seed))
    return mesh, init.x.T.ravel().copy(), np.tile(init.sl, params.n_myofibrils), init.grips


@pytest.mark.parametrize("fraction", [1.0, 0.5])
def test_force_balance_while_relaxing_with_damaged_sarcomeres(params, fraction):
    """The cut sums equal the grip force with capacities below 1 and a relaxing stimulation."""
    mesh, x, lce, grips = _start(params, fraction)
    solver = make_integrator("default", mesh, atol_um=1e-6, newton_tol_um=1e-11)
    capacity = np.random.default_rng(1).uniform(0.0, 1.0, lce.size)
    solver.set_capacity(capacity)
    solver.start_phase(0.0, x, lce, grips, (-60.0, 60.0), 0.0, 0.05)
    solver.advance_to(0.08)
    assert_force_balance(solver)


def test_capacity_reaches_every_part_of_a_partitioned_fiber(params):
    """No capacity left: a stimulated null fiber moves exactly as an unstimulated one."""
    mesh, x, lce, grips = _start(params, 0.0)
    solver = make_integrator("default", mesh)
    assert isinstance(solver, PartitionedIntegrator)
    solver.set_capacity(np.zeros(lce.size))
    solver.start_phase(0.0, x, lce, grips, (-30.0, 30.0), 0.0)
    solver.advance_to(0.05)
    passive = make_integrator("default", build(params, np.zeros((params.n_myofibrils + 1,
                                                                  params.n_sarcomeres - 1), bool),
                                               2.45, np.random.default_rng(0))[0])
    passive.start_phase(0.0, x, lce, grips, (-30.0, 30.0), None)
    passive.advance_to(0.05)
    assert np.abs(solver.x - passive.x).max() < 1e-9


def test_rest_returns_every_contraction_to_the_same_relaxed_state(off_and_on):
    """Each rest ends at rest (no drift left) and in the state the first rest ended in, so the
    next contraction starts where the first did (M-20: why 4 s)."""
    ts = off_and_on[0].time_series
    rests = ts[ts.phase == "rest"].groupby("contraction")
    ends = rests.stress_kPa.last()
    assert len(ends) == 3  # before contraction 1 and after contractions 1 and 2
    assert np.allclose(ends, ends.iloc[0], rtol=1e-4)
    drift = rests.stress_kPa.apply(lambda s: abs(s.iloc[-1] - s.iloc[-2]))
    assert (drift < 1e-4 * ends).all()
    assert np.allclose(rests.mean_sl_um.last(), rests.mean_sl_um.last().iloc[0], atol=1e-9)


def test_isometric_phase_matches_a_fixed_end_run(params):
    ecc = fiber.simulate(Eccentric(n_contractions=1, isometric_s=0.2, rest_s=0.0, sl_activation_um=2.6),
                         params, fiber.Desmin(fraction=0.5), seed=2)
    fe = fiber.simulate(fiber.FixedEnd(sl_activation_um=2.6, activation_duration_s=0.2, sample_interval_s=0.005),
                        params, fiber.Desmin(fraction=0.5), seed=2)
    a = ecc.time_series[ecc.time_series.phase == "isometric"]
    b = fe.time_series[fe.time_series.phase == "activation"]
    assert len(a) == len(b) == 40
    assert np.allclose(a.t_activation_s, b.t_activation_s, atol=1e-12)
    assert np.allclose(a.stress_kPa, b.stress_kPa, rtol=1e-6, atol=1e-6)
    assert np.allclose(a.mean_stagger_um, b.mean_stagger_um, rtol=1e-5, atol=1e-9)
    assert ecc.contractions.isometric_stress_kPa.iloc[0] == pytest.approx(fe.summary["final_stress_kPa"], rel=1e-6)


def test_without_damage_every_contraction_is_the_same(off_and_on):
    c = off_and_on[0].contractions
    assert list(c.contraction) == [1, 2, 3]
    for col in ("isometric_stress_kPa", "peak_stress_kPa", "stretch_end_stress_kPa", "max_sl_um",
                "peak_ecm_link_force_nN", "overstretched_fraction", "peak_stagger_um"):
        assert np.allclose(c[col], c[col].iloc[0], rtol=1e-4), col
    assert (c.capacity_after == 1.0).all()
    assert abs(off_and_on[0].summary["force_decline"]) < 1e-3
    # the lengthening is eccentric: force rises above the isometric force (M-2, up to 1.8 P0)
    assert (c.peak_stress_kPa > 1.3 * c.isometric_stress_kPa).all()


def test_damage_law_takes_the_stated_fraction_of_overstretched_sarcomeres(off_and_on, params):
    off, on = off_and_on
    c = on.contractions
    first = c.iloc[0]
    assert first.overstretched_fraction > 0  # 20 % strain pops sarcomeres in this fiber
    # contraction 1 is before any damage: identical to the run without the law
    assert first.peak_stress_kPa == off.contractions.peak_stress_kPa.iloc[0]
    assert first.capacity_after == pytest.approx(1.0 - 0.5 * first.overstretched_fraction)
    assert (np.diff(c.capacity_after) <= 0).all()
    assert on.summary["force_decline"] > 0.01
    assert on.summary["capacity_lost"] == pytest.approx(1.0 - c.capacity_after.iloc[-1])
    cap = on.sarcomeres.capacity_final.to_numpy()
    assert cap.mean() == pytest.approx(c.capacity_after.iloc[-1])
    assert set(np.round(cap, 12)) <= {1.0, 0.5, 0.25, 0.125}  # halved once per overstretched contraction
    assert "capacity_final" not in fiber.simulate(fiber.FixedEnd(activation_duration_s=0.1), params).sarcomeres


def test_outputs_per_sample_and_per_contraction(off_and_on, params):
    r = off_and_on[0]
    ts = r.time_series
    for col in ("contraction", "max_sl_um", "overstretched_fraction", "desmin_force_nN", "ecm_link_force_nN"):
        assert col in ts
    assert (ts.ecm_link_force_nN <= ts.desmin_force_nN + 1e-9).all()
    c = r.contractions
    per = ts[ts.contraction > 0].groupby("contraction")
    assert np.allclose(per.max_sl_um.max(), c.max_sl_um)
    assert np.allclose(per.ecm_link_force_nN.max(), c.peak_ecm_link_force_nN)
    assert r.summary["n_contractions"] == 3
    # the summary lists every contraction's values too
    assert r.summary["isometric_stress_by_contraction_kPa"] == list(c.isometric_stress_kPa)
    assert r.summary["peak_ecm_link_force_by_contraction_nN"] == list(c.peak_ecm_link_force_nN)
    assert r.summary["overstretched_fraction_by_contraction"] == list(c.overstretched_fraction)


def test_null_carries_no_link_force(params):
    r = fiber.simulate(Eccentric(**{**TINY, "n_contractions": 1}), params, fiber.Desmin(fraction=0.0), seed=1)
    assert (r.time_series.desmin_force_nN == 0).all()
    assert r.summary["ecm_link_load_first_nN"] == 0


def test_link_forces_are_eq1_and_ecm_links_are_the_interface_ones(params):
    mesh, x, _, _ = _start(params, 1.0)
    x = x + np.random.default_rng(0).normal(0, 0.05, x.size)
    links = mesh.links
    d = x[links.b] - x[links.a]
    expected = links.k * fiber.model.constitutive.desmin_extension_curve(d, links.rest)
    assert np.allclose(obs.link_forces(x, mesh), expected)
    ecm = obs.ecm_links(mesh)
    # the planar sheet: 2 of the R + 1 interfaces touch an ECM row, N - 1 links each
    assert ecm.sum() == 2 * (params.n_sarcomeres - 1)


def test_same_seed_same_contractions(params):
    a = fiber.simulate(Eccentric(**{**TINY, "n_contractions": 2}, damage_fraction=0.3), params,
                       fiber.Desmin(fraction=0.5, placement="ecm"), seed=5)
    b = fiber.simulate(Eccentric(**{**TINY, "n_contractions": 2}, damage_fraction=0.3), params,
                       fiber.Desmin(fraction=0.5, placement="ecm"), seed=5)
    pd.testing.assert_frame_equal(a.contractions, b.contractions)


def test_paper_scheme_agrees(params):
    """The study's outcomes agree with the paper's explicit scheme: stresses, lengths and stagger
    within 0.5 %, link-force peaks (reached while the fiber relaxes around popped sarcomeres)
    within 2 %. The stress at an instant while a sarcomere pops converges slowly in atol: 3 %
    apart here at the end of the stretch (N-8); no study outcome is such an instant."""
    proto = Eccentric(n_contractions=1, isometric_s=0.1, hold_s=0.0, relax_s=0.05, rest_s=0.2, strain=0.05)
    a = fiber.simulate(proto, params, fiber.Desmin(), seed=1).contractions.iloc[0]
    b = fiber.simulate(proto, params, fiber.Desmin(), seed=1, integrator="paper").contractions.iloc[0]
    assert a.overstretched_fraction == b.overstretched_fraction > 0
    for col in ("isometric_stress_kPa", "peak_stress_kPa", "max_sl_um", "peak_stagger_um"):
        assert a[col] == pytest.approx(b[col], rel=5e-3), col
    for col in ("peak_ecm_link_force_nN", "peak_desmin_force_nN"):
        assert a[col] == pytest.approx(b[col], rel=2e-2), col


def test_result_file_keeps_the_contractions(off_and_on, tmp_path):
    r = off_and_on[1]
    back = fiber.read_result(r.to_parquet(tmp_path / "e.parquet"))
    assert isinstance(back.protocol, Eccentric)
    pd.testing.assert_frame_equal(back.contractions, r.contractions, check_dtype=False, check_like=True)
    assert back.time_series.contraction.dtype == np.int64


def test_cli_runs_eccentric_and_names_a_bad_field(tmp_path):
    out = tmp_path / "e.parquet"
    cmd = [sys.executable, "-m", "fiber.cli", "run", "eccentric", "--myofibrils", "3", "--sarcomeres", "20",
           "--protocol-param", "n_contractions=2", "--protocol-param", "rest_s=0.5", "--out", str(out),
           "--no-progress"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert '"force_decline"' in done.stdout
    assert len(fiber.read_result(out).contractions) == 2
    bad = subprocess.run(cmd[:-3] + ["--protocol-param", "strain=0.9", "--out", str(tmp_path / "b.parquet")],
                         capture_output=True, text=True)
    assert bad.returncode == 2
    assert "strain" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "b.parquet").exists()


# ------------------------------------------------------------------ the damage law by hand
def _state_with_sarcomeres(mesh, sl_um):
    """A state of ``mesh`` whose myofibril sarcomeres have the lengths ``sl_um`` (R, N) [um];
    every row (ECM rows too) starts at x = 0."""
    g = np.zeros((mesh.nrow, mesh.n_elem + 1))
    g[obs.myofibril_rows(mesh), 1:] = np.cumsum(sl_um, axis=1)
    return g.T.ravel()  # the flat state: Z-disk column by column (obs.grid)


class _CapacitySink:
    """Stands in for the integrator: keeps what the damage law hands it."""

    def __init__(self):
        self.capacity = None

    def set_capacity(self, capacity):
        self.capacity = capacity.copy()


@pytest.mark.parametrize("damage", [0.2, 0.3, 0.9, 1.0])
def test_damage_law_keeps_one_minus_the_fraction_per_overstretched_contraction(damage):
    """Three contractions on a 3 x 4 fiber whose sarcomere lengths are set by hand: a sarcomere
    past damage_sl_um in k of them keeps (1 - damage)^k of its active capacity (M-22)."""
    params = fiber.Params(n_myofibrils=3, n_sarcomeres=4)
    protocol = Eccentric(n_contractions=3, damage_fraction=damage, damage_sl_um=3.5)
    short = np.full((3, 4), 2.5)
    # myofibril 1, sarcomere 2 overstretched in every contraction (4.2 um, beyond overlap);
    # myofibril 3, sarcomere 4 in the second only (3.7 um: past damage_sl_um, within overlap);
    # myofibril 2, sarcomere 1 reaches exactly 3.5 um (not past it)
    popped = {1: [(0, 1, 4.2)], 2: [(0, 1, 4.2), (2, 3, 3.7)], 3: [(0, 1, 4.2)]}
    mesh = _start(params, 1.0)[0]
    log, solver = ContractionLog(protocol, mesh, params), _CapacitySink()
    for k in (1, 2, 3):
        sl = short.copy()
        sl[1, 0] = 3.5
        for r, j, length in popped[k]:
            sl[r, j] = length
        phase = Phase("isometric", 0.1, (0.0, 0.0), "start", np.array([0.1]), contraction=k)
        log.begin_phase(phase, solver)
        for s in (short, sl):  # the longest SL of the contraction counts, not the last
            row = log.observe(_state_with_sarcomeres(mesh, s))
            log.sample(phase, dict(row, stress_kPa=100.0, mean_stagger_um=0.0))
    log.finish(solver)
    keep = 1.0 - damage
    expected = np.ones((3, 4))
    expected[0, 1] = keep ** 3
    expected[2, 3] = keep
    np.testing.assert_allclose(log.capacity.reshape(3, 4), expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(solver.capacity, expected.ravel(), rtol=0, atol=1e-15)
    table = log.table()
    np.testing.assert_allclose(table.overstretched_fraction, [1 / 12, 2 / 12, 1 / 12])
    np.testing.assert_allclose(table.capacity_after,
                               [(11 + keep) / 12, (10 + keep ** 2 + keep) / 12, (10 + keep ** 3 + keep) / 12])
    np.testing.assert_allclose(table.capacity_before.iloc[1:], table.capacity_after.iloc[:-1])
    assert log.summary()["capacity_lost"] == pytest.approx(1.0 - (10 + keep ** 3 + keep) / 12)


def test_damage_law_at_a_fraction_other_than_a_half_in_a_run(params):
    """A real run at damage 0.2: the first contraction takes 0.2 of the capacity of the share it
    overstretched, every later one that overstretches takes more, and each sarcomere is left
    with 0.8 to the power of the contractions it was overstretched in."""
    on = fiber.simulate(Eccentric(**TINY, strain=0.2, damage_fraction=0.2), params, fiber.Desmin(), seed=3)
    c = on.contractions
    assert (c.overstretched_fraction > 0).all()
    assert c.capacity_after.iloc[0] == pytest.approx(1.0 - 0.2 * c.overstretched_fraction.iloc[0])
    assert (np.diff(c.capacity_after) < 0).all()  # capacity left keeps being taken
    cap = on.sarcomeres.capacity_final.to_numpy()
    powers = np.log(cap) / np.log(0.8)
    np.testing.assert_allclose(powers, np.round(powers), atol=1e-9)
    assert set(np.round(powers).astype(int)) <= {0, 1, 2, 3} and powers.max() >= 1
    assert cap.mean() == pytest.approx(c.capacity_after.iloc[-1])
    # all capacity gone where it popped: those sarcomeres develop nothing after the first
    dead = fiber.simulate(Eccentric(**TINY, strain=0.2, damage_fraction=1.0), params, fiber.Desmin(), seed=3)
    d = dead.contractions
    assert set(dead.sarcomeres.capacity_final) == {0.0, 1.0}
    assert d.capacity_after.iloc[0] == pytest.approx(1.0 - d.overstretched_fraction.iloc[0])
    assert d.isometric_stress_kPa.iloc[1] < 0.5 * d.isometric_stress_kPa.iloc[0]
