"""Wrong input never gives a wrong answer, a traceback or a silent hour.

The public API checks its arguments as the CLI does, derived constants that overflow or vanish
are refused naming their fields, an arithmetic fault of a run is a SimulationError, Ctrl-C and
a failed write end ``fiber run`` with one line and nothing written.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fiber
from fiber import cli

TINY = fiber.Params(n_myofibrils=2, n_sarcomeres=6)
SHORT = fiber.FixedEnd(activation_duration_s=0.02)
FIBER = str(Path(sys.executable).parent / "fiber")  # the installed console script


def _as_at_a_terminal():
    """A job started in the background of a script inherits SIGINT ignored, and Python then
    leaves it ignored; a user's shell gives the default, which Python turns into Ctrl-C."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("desmin, links, fraction", [
    (0.0, 0, 0.0), (0, 0, 0.0), ("null", 0, 0.0), (1.0, 15, 1.0), ("wt", 15, 1.0),
    (None, 15, 1.0), (fiber.Desmin(fraction=0.0), 0, 0.0),
])
def test_simulate_reads_desmin_as_the_cli_does(desmin, links, fraction):
    # desmin=0.0 once simulated a wild-type fiber: `desmin or Desmin()` took 0.0 for "not given"
    r = fiber.simulate(SHORT, TINY, desmin, seed=1)
    assert (r.summary["n_links"], r.summary["desmin_fraction"]) == (links, fraction)


def test_simulate_takes_a_partial_fraction():
    r = fiber.simulate(SHORT, TINY, 0.5, seed=1)
    assert r.summary["desmin_fraction"] == 0.5
    assert 0 < r.summary["n_links"] < 15


@pytest.mark.parametrize("desmin", [[1.0], {"fraction": 1.0}, True, object()])
def test_simulate_refuses_any_other_desmin_naming_the_argument(desmin):
    with pytest.raises(TypeError, match="^desmin: expected a fiber.Desmin"):
        fiber.simulate(SHORT, TINY, desmin, seed=1)


@pytest.mark.parametrize("params", [{"n_myofibrils": 2}, "default", 0])
def test_simulate_refuses_params_that_are_not_params(params):
    with pytest.raises(TypeError, match="^params: expected a fiber.Params"):
        fiber.simulate(SHORT, params, "wt", seed=1)


def test_a_desmin_string_outside_the_choices_is_a_parameter_error():
    with pytest.raises(fiber.ParameterError, match="desmin 'fraction'.*'half'"):
        fiber.simulate(SHORT, TINY, "half", seed=1)
    with pytest.raises(fiber.ParameterError, match="desmin 'fraction'"):
        fiber.simulate(SHORT, TINY, 1.5, seed=1)


@pytest.mark.parametrize("field, value, limit", [
    ("myofibril_spacing_nm", 1e-300, "thinner than an atom"),  # divided by zero in a kernel
    ("myofibril_spacing_nm", 1e-12, "thinner than an atom"),  # 49,137 steps for 2 x 6
    ("desmin_filament_diameter_nm", 1e200, "longer than a muscle"),  # ** 2 overflowed
    ("tendon_modulus_MPa", 1e7, "stiffer than diamond"),
    ("max_contractile_stress_kPa", 1e13, "stress above diamond's modulus"),
])
def test_values_beyond_a_physical_limit_are_refused_naming_the_field_and_the_limit(field, value, limit):
    with pytest.raises(fiber.ParameterError) as err:
        fiber.Params.create(**{field: value})
    message = str(err.value)
    assert message.startswith(f"parameter '{field}': ") and limit in message


def test_every_hard_limit_admits_the_plausible_range():
    from fiber.model.params import HARD_LIMITS
    from fiber.model.plausibility import plausible_range

    for name, (low, high, _) in HARD_LIMITS.items():
        plausible = plausible_range(name)
        if plausible is not None:
            assert low <= plausible[0] and plausible[1] < high, name


@pytest.mark.parametrize("protocol, message", [
    (fiber.FixedEnd(sample_interval_s=1e-12), "asks for 2.5e+12 samples"),
    (fiber.PassiveStretch(grip_speed_mm_per_s=1e-12), "more than a day"),
    (fiber.Eccentric(rest_sample_interval_s=1e-9), "samples, more than 50,000"),
])
def test_a_protocol_longer_than_a_day_or_sampled_too_often_is_refused_before_any_work(protocol, message):
    t0 = time.perf_counter()
    with pytest.raises(fiber.ParameterError, match=f"protocol {protocol.kind} .*{re.escape(message)}"):
        fiber.simulate(protocol, TINY, "wt", seed=1)
    assert time.perf_counter() - t0 < 5.0  # the sample times were never made


@pytest.mark.parametrize("overrides, field, constant", [
    ({"passive_viscosity_kPa_s": 1e308, "mesh_depth_um": 1e3}, "passive_viscosity_kPa_s",
     "c_myofibril_nNs_per_um"),
    ({"vmax_L_per_s": 1e308}, "vmax_L_per_s", "vmax_um_per_s"),
    # underflows to zero: the SE stiffness divides by it
    ({"max_contractile_stress_kPa": 5e-324}, "max_contractile_stress_kPa", "p0_nN"),
])
def test_derived_constants_that_overflow_or_vanish_are_refused_naming_their_fields(overrides, field, constant):
    with pytest.raises(fiber.ParameterError) as err:
        fiber.Params.create(**overrides)
    message = str(err.value)
    assert f"derived constant {constant}" in message and field in message


def _faulting_steps(*args, **kwargs):
    yield from ()
    raise ZeroDivisionError("division by zero")


def test_an_arithmetic_fault_in_a_kernel_is_a_simulation_error_naming_the_suspects(monkeypatch):
    monkeypatch.setattr("fiber.run.simulation.step_phases", _faulting_steps)
    params = TINY.replace(myofibril_spacing_nm=1.0)  # implausible (10-50 nm), within the limits
    with pytest.raises(fiber.SimulationError) as err:
        fiber.simulate(SHORT, params, "wt", seed=1)
    message = str(err.value)
    assert "arithmetic fault" in message and "ZeroDivisionError" in message
    assert "myofibril_spacing_nm = 1" in message and "at t = 0 s" in message


def test_cli_simulation_failure_is_one_line_not_a_traceback(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr("fiber.run.simulation.step_phases", _faulting_steps)
    out = tmp_path / "x.parquet"
    status = cli.main(["run", "fixed-end", "--myofibrils", "2", "--sarcomeres", "6",
                       "--protocol-param", "activation_duration_s=0.02", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 3 and "Traceback" not in err
    assert "fiber: simulation failed, no result written: arithmetic fault" in err
    assert not out.exists()


def test_ctrl_c_says_interrupted_exits_130_and_writes_nothing(tmp_path):
    out = tmp_path / "long.parquet"
    # ten lengthening contractions of a 10 x 200 fiber: about a minute of work
    proc = subprocess.Popen([FIBER, "run", "eccentric", "--no-progress", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path, preexec_fn=_as_at_a_terminal)
    time.sleep(8.0)  # past the imports (~2 s), inside the run (~1 min)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == "fiber: interrupted"
    assert "Traceback" not in stderr
    assert not out.exists()
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]


def test_a_failed_write_names_the_path_and_what_to_do(tmp_path, monkeypatch, capsys):
    def full(self, path):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(fiber.Result, "to_parquet", full)
    out = tmp_path / "r.parquet"
    status = cli.main(["run", "fixed-end", "--myofibrils", "2", "--sarcomeres", "6",
                       "--protocol-param", "activation_duration_s=0.02", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    assert f"could not write the result to {out}: No space left on device" in err
    assert "Free some space, or give another --out" in err


def test_a_folder_that_cannot_be_made_is_named(tmp_path, capsys):
    (tmp_path / "taken").write_text("a file where the result's folder would go")
    out = tmp_path / "taken" / "r.parquet"
    status = cli.main(["run", "fixed-end", "--myofibrils", "2", "--sarcomeres", "6",
                       "--protocol-param", "activation_duration_s=0.02", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and str(out) in err and "Traceback" not in err


# ---------------------------------------------------------------- the step watch (N-4)

# a desmin filament 1 mm thick (within P-4's limits, 1e10 x too stiff) collapses the steps
STIFF = TINY.replace(desmin_filament_diameter_nm=1e6)


def test_the_step_loop_handed_back_in_chunks_gives_the_same_run_bit_for_bit(monkeypatch):
    from fiber.numerics.solvers import implicit

    reference = fiber.simulate(SHORT, TINY, "null", seed=2)
    monkeypatch.setattr(implicit, "CHUNK_ATTEMPTS", 3)  # back to Python every 3 attempts
    chunked = fiber.simulate(SHORT, TINY, "null", seed=2)
    assert chunked.summary["n_steps"] == reference.summary["n_steps"] > 3
    for table in ("time_series", "stagger", "sl_trace", "sarcomeres"):
        a, b = getattr(reference, table), getattr(chunked, table)
        assert a.equals(b), table


def test_a_collapsing_step_size_is_said_while_the_run_goes_on_and_a_budget_stops_it():
    from fiber.errors import StepSizeWarning

    with pytest.warns(StepSizeWarning, match=r"the step size collapsed: .* mean step .* s .*"
                      r"node at row \d+, column \d+ sets the step.*Ctrl-C stops it"):
        with pytest.raises(fiber.SimulationError, match="step budget exhausted .*max_steps 30,000"):
            fiber.simulate(SHORT, STIFF, "wt", seed=1, max_steps=30_000)


def test_plausible_runs_never_warn_of_the_step_size():
    from fiber.errors import StepSizeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error", StepSizeWarning)
        fiber.simulate(fiber.FixedEnd(sl_activation_um=3.6, activation_duration_s=1.0),
                       fiber.Params(n_myofibrils=4, n_sarcomeres=20), "wt", seed=1)  # it pops


def test_cli_says_the_steps_collapsed_and_ctrl_c_stops_the_run(tmp_path):
    out = tmp_path / "stiff.parquet"
    proc = subprocess.Popen([FIBER, "run", "fixed-end", "--no-progress", "--myofibrils", "2",
                             "--sarcomeres", "6", "--param", "desmin_filament_diameter_nm=1e6",
                             "--protocol-param", "activation_duration_s=0.5", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_as_at_a_terminal)
    lines = []
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        lines.append(line)
        if "fiber: warning: the step size collapsed" in line or not line:
            break
    assert "fiber: warning: the step size collapsed" in lines[-1], lines
    assert proc.poll() is None  # still running: the user decides
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=120)
    assert proc.returncode == 130 and rest.strip().splitlines()[-1] == "fiber: interrupted"
    assert not out.exists()


# ---------------------------------------------------------------- every numeric field, tiny to huge

FIXED_MESH = {"n_myofibrils", "n_sarcomeres"}  # the fiber stays tiny: the values are the test
PROTOCOLS = {cls: cls(activation_duration_s=0.02) if cls is fiber.FixedEnd else
             cls(n_contractions=1, rest_s=0.1) if cls is fiber.Eccentric else cls()
             for cls in (fiber.PassiveStretch, fiber.FixedEnd, fiber.Eccentric)}
WALL_BOUND_S = 120.0  # a 2 x 6 run takes under a second with plausible values, 50,000 samples ~25 s


def _numeric_fields(model) -> list[str]:
    return [name for name, f in type(model).model_fields.items()
            if f.annotation in (float, int, float | None, int | None) and name not in FIXED_MESH]


def _scaled(default: float | int | None, is_int: bool):
    """Values from 1e-12 to 1e12 times the default (log-uniform), and the edges 0 and -1."""
    base = 1.0 if not default else abs(default)
    factors = st.floats(-12, 12).map(lambda e: base * 10.0 ** e)
    edge = st.sampled_from([0.0, -1.0, base])
    values = st.one_of(factors, edge)
    return values.map(lambda v: int(min(v, 1e9)) if is_int else v)


@st.composite
def _case(draw):
    target = draw(st.sampled_from(["params", *PROTOCOLS]))
    model = TINY if target == "params" else PROTOCOLS[target]
    name = draw(st.sampled_from(_numeric_fields(model)))
    field = type(model).model_fields[name]
    default = getattr(model, name)
    value = draw(_scaled(default, field.annotation in (int, int | None)))
    return target, name, value


@pytest.fixture(scope="module")
def compiled_kernels():
    """Compile (or load) the kernels once, so that the time bound measures runs alone."""
    for protocol in PROTOCOLS.values():
        fiber.simulate(protocol, TINY, "wt", seed=1)


@settings(max_examples=120, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(case=_case())
def test_any_single_value_gives_a_finite_result_or_the_projects_error(compiled_kernels, case):
    target, name, value = case
    params, protocol = TINY, PROTOCOLS[fiber.FixedEnd]
    t0 = time.perf_counter()
    try:
        if target == "params":
            params = fiber.Params.create(**{**TINY.model_dump(), name: value})
        else:
            protocol = target.create(**{**PROTOCOLS[target].model_dump(), name: value})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # implausible values warn: that is their purpose
            # a collapsing step size (N-4) goes on until stopped: here the budget stops it
            result = fiber.simulate(protocol, params, "wt", seed=1, max_steps=100_000)
    except (fiber.ParameterError, fiber.SimulationError):
        return
    finally:
        assert time.perf_counter() - t0 < WALL_BOUND_S, (target, name, value)
    numbers = {k: v for k, v in result.summary.items()
               if isinstance(v, float) and k not in ("wall_s",)}
    assert all(np.isfinite(v) or np.isnan(v) for v in numbers.values())
    assert np.isfinite(result.time_series["stress_kPa"]).all(), (target, name, value)
