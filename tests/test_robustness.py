"""Wrong input never gives a wrong answer, a traceback or a silent hour.

The public API checks its arguments as the CLI does, derived constants that overflow or vanish
are refused naming their fields, an arithmetic fault of a run is a SimulationError, Ctrl-C and
a failed write end ``fiber run`` with one line and nothing written.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import fiber
from fiber import cli

TINY = fiber.Params(n_myofibrils=2, n_sarcomeres=6)
SHORT = fiber.FixedEnd(activation_duration_s=0.02)
FIBER = str(Path(sys.executable).parent / "fiber")  # the installed console script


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


@pytest.mark.parametrize("field, value, constant", [
    ("desmin_filament_diameter_nm", 1e200, "k_desmin_nN_per_um"),  # ** 2 raised OverflowError
    ("myofibril_diameter_um", 1e200, "area_myofibril_um2"),
    ("tendon_modulus_MPa", 1e306, "k_tendon_nN_per_um"),
    ("max_contractile_stress_kPa", 5e-324, "p0_nN"),  # underflows to zero: a division by it
])
def test_derived_constants_that_overflow_or_vanish_are_refused_naming_their_fields(field, value, constant):
    overrides = {field: value}
    if field == "myofibril_diameter_um":
        overrides["myofibril_section"] = "circle"
    with pytest.raises(fiber.ParameterError) as err:
        fiber.Params.create(**overrides)
    message = str(err.value)
    assert f"derived constant {constant}" in message and field in message
    assert "Traceback" not in message


def test_an_arithmetic_fault_in_a_kernel_is_a_simulation_error_naming_the_suspects():
    # a spacing 300 orders of magnitude below its range divides by zero in a compiled kernel
    params = TINY.replace(myofibril_spacing_nm=1e-300)
    with pytest.raises(fiber.SimulationError) as err:
        fiber.simulate(SHORT, params, "wt", seed=1)
    message = str(err.value)
    assert "arithmetic fault" in message and "ZeroDivisionError" in message
    assert "myofibril_spacing_nm = 1e-300" in message and "at t = " in message


def test_cli_arithmetic_fault_is_one_line_not_a_traceback(tmp_path):
    out = tmp_path / "x.parquet"
    proc = subprocess.run([FIBER, "run", "fixed-end", "--myofibrils", "2", "--sarcomeres", "6",
                           "--param", "myofibril_spacing_nm=1e-300", "--protocol-param",
                           "activation_duration_s=0.02", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "fiber: simulation failed, no result written: arithmetic fault" in proc.stderr
    assert not out.exists()


def test_ctrl_c_says_interrupted_exits_130_and_writes_nothing(tmp_path):
    out = tmp_path / "long.parquet"
    # ten lengthening contractions of a 10 x 200 fiber: about a minute of work
    proc = subprocess.Popen([FIBER, "run", "eccentric", "--no-progress", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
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
