"""The ``fiber`` command line: run, summary, params; bad input and failures."""

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import fiber
from fiber.cli import main

TINY = dict(n_myofibrils=3, n_sarcomeres=10)


def test_cli_run_and_summary(tmp_path, capsys):
    out = tmp_path / "run.parquet"
    assert main(["run", "fixed-end", "--myofibrils", "3", "--sarcomeres", "10", "--desmin", "null",
                 "--seed", "2", "--protocol-param", "activation_duration_s=0.2", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["summary", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)
    for key in ("fixed_end_stress_kPa", "protocol", "seed", "wall_s", "final_mean_stagger_um"):
        assert key in summary
    assert summary["protocol"] == "fixed-end" and summary["seed"] == 2 and summary["desmin"] == "null"


@pytest.mark.parametrize("args, needle", [
    (["--param", "desmin_modulus_MPa=-2"], "desmin_modulus_MPa"),
    (["--param", "desmin_modulus_MPa=inf"], "finite"),
    (["--protocol-param", "sl_end_um=nan"], "sl_end_um"),
    (["--param", "bogus=1"], "bogus"),
    (["--desmin", "1.7"], "fraction"),
    (["--placement", "edges", "--desmin", "0.5"], "placement"),
    (["--myofibrils", "1"], "n_myofibrils"),
    (["--integrator", "rk4"], "integrator"),
    (["--geometry", "cube"], "geometry"),
    (["--linear-solver", "lu"], "linear_solver"),
    (["--integrator", "paper", "--linear-solver", "pcg"], "--linear-solver"),
    (["--myofibrils", "100000", "--sarcomeres", "100000"], "GiB"),  # beyond this machine's memory
])
def test_cli_rejects_bad_input_before_work(tmp_path, capsys, args, needle):
    out = tmp_path / "x.parquet"
    assert main(["run", "passive", "--out", str(out), *args]) == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("args, needle", [
    # the paper scheme's explicit passive term goes unstable when lambda is tiny
    (["passive", "--integrator", "paper", "--param", "passive_lambda_um=0.05",
      "--protocol-param", "sl_end_um=6.0"], "non-physical element length"),
    # a desmin link 1e16 times too stiff, within the physical limits (P-4): the default
    # integrator's step size underflows
    (["fixed-end", "--myofibrils", "2", "--sarcomeres", "6", "--param", "desmin_modulus_MPa=1.2e6",
      "--param", "desmin_filament_diameter_nm=1e6", "--param", "myofibril_spacing_nm=0.1"],
     "step size underflow"),
])
def test_cli_blow_up_of_a_real_run_writes_nothing(tmp_path, capsys, args, needle):
    out = tmp_path / "x.parquet"
    code = main(["run", *args, "--myofibrils", "4", "--sarcomeres", "20", "--seed", "1",
                 "--no-progress", "--out", str(out)])
    err = capsys.readouterr().err
    failure = [line for line in err.splitlines() if not line.startswith("fiber: warning:")]
    assert code == 3 and len(failure) == 1, err
    assert needle in failure[0] and "no result written" in failure[0]
    assert re.search(r"at t = [0-9.e+-]+ s, row \d+, column \d+", failure[0]), failure[0]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_cli_refuses_an_unstable_paper_step(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    code = main(["run", "fixed-end", "--myofibrils", "3", "--sarcomeres", "10", "--integrator", "paper",
                 "--param", "passive_viscosity_kPa_s=0.005", "--out", str(out)])
    assert code == 2 and "stability limit" in capsys.readouterr().err
    assert not out.exists()


def test_cli_params_lists_units(capsys):
    assert main(["params", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["max_contractile_stress_kPa"]["value"] == 368.0
    assert "[kPa]" in table["max_contractile_stress_kPa"]["description"]


# the `fiber` command pip installed beside this interpreter (project.scripts in pyproject.toml)
FIBER = Path(sys.executable).parent / "fiber"


def test_console_script_installed():
    proc = subprocess.run([str(FIBER), "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == f"fiber {fiber.__version__}"
    # the exit status is main's: a bad parameter is 2, named on stderr
    bad = subprocess.run([str(FIBER), "run", "passive", "--param", "bogus=1", "--out", "x.parquet"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "bogus" in bad.stderr and "Traceback" not in bad.stderr


def test_progress_callback_reaches_one():
    seen = []
    fiber.simulate(fiber.FixedEnd(activation_duration_s=0.2), fiber.Params(**TINY), progress=seen.append)
    assert seen[-1] == 1.0 and all(0 < a <= b for a, b in zip(seen, seen[1:]))


@pytest.mark.parametrize("args, needles", [
    (["--myofibrils", "2", "--param", "n_myofibrils=0"], ["--myofibrils 2", "n_myofibrils=0"]),
    (["--sarcomeres", "30", "--param", "n_sarcomeres=40"], ["--sarcomeres 30", "n_sarcomeres=40"]),
    (["--param", "desmin_modulus_MPa=1", "--param", "desmin_modulus_MPa=2"], ["desmin_modulus_MPa", "'1'", "'2'"]),
    (["--protocol-param", "sl_end_um=4", "--protocol-param", "sl_end_um=3"], ["sl_end_um", "'4'", "'3'"]),
])
def test_cli_refuses_conflicting_options_naming_both(tmp_path, capsys, args, needles):
    out = tmp_path / "x.parquet"
    assert main(["run", "passive", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert all(n in err for n in needles), err
    assert "Traceback" not in err and not out.exists()


def test_cli_accepts_an_option_repeated_with_the_same_value(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    assert main(["run", "fixed-end", "--myofibrils", "3", "--param", "n_myofibrils=3", "--sarcomeres", "10",
                 "--protocol-param", "activation_duration_s=0.1", "--out", str(out)]) == 0
    assert fiber.read_metadata(out)["params"]["n_myofibrils"] == 3


def test_cli_warns_about_an_implausible_run_and_still_writes_it(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    code = main(["run", "fixed-end", "--myofibrils", "4", "--sarcomeres", "20",
                 "--param", "max_contractile_stress_kPa=1e6", "--param", "tendon_modulus_MPa=5",
                 "--protocol-param", "activation_duration_s=0.5", "--out", str(out)])
    err = capsys.readouterr().err.splitlines()
    assert code == 0 and out.exists()
    warnings = [line for line in err if line.startswith("fiber: warning: ")]
    assert len(warnings) == 3, err
    assert "max_contractile_stress_kPa = 1e+06" in warnings[0] and "150-600" in warnings[0]
    assert "tendon_modulus_MPa = 5" in warnings[1]
    assert "lt_zero_short_um = 1.27 um" in warnings[2]
    assert len(fiber.read_metadata(out)["summary"]["warnings"]) == 3


def test_cli_params_shows_plausible_ranges(capsys):
    assert main(["params"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "plausible" in lines[0]
    row = next(line for line in lines if line.startswith("max_contractile_stress_kPa"))
    assert "150 - 600" in row and "368.0" in row
    assert main(["params", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert table["max_contractile_stress_kPa"]["plausible"] == [150.0, 600.0]
    assert table["n_sarcomeres"]["plausible"] is None  # mesh sizes have no plausible range


@pytest.mark.parametrize("buffered", [True, False])
@pytest.mark.parametrize("launcher", ["installed", "module"])
def test_cli_survives_a_closed_pipe(launcher, buffered):
    """`fiber params | head -1`, when head has left before fiber writes: no error, status 0,
    from the installed command and from `python -m fiber.cli`. The reader's end is closed
    before fiber starts (no race on the pipe buffer), and stdout is block-buffered as in a
    user's shell (this suite may run with PYTHONUNBUFFERED set)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    command = [str(FIBER)] if launcher == "installed" else [sys.executable, "-m", "fiber.cli"]
    read, write = os.pipe()
    os.close(read)
    try:
        proc = subprocess.run([*command, "params"], stdout=write, stderr=subprocess.PIPE,
                              text=True, env=env)
    finally:
        os.close(write)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


def _options(parser):
    """(command, action) for every option of the parser and its subcommands."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from ((name, a) for a in sub._actions)
        else:
            yield "fiber", action


def test_every_cli_option_says_what_it_does_and_its_default():
    from fiber.cli import _parser

    for command, action in _options(_parser()):
        if isinstance(action, argparse._SubParsersAction | argparse._HelpAction | argparse._VersionAction):
            continue
        assert action.help, f"{command} {action.dest}: no help text"
        if action.option_strings:  # an option, not a positional argument
            assert "default" in action.help or action.required, (
                f"{command} {action.option_strings[0]}: help text names no default")


def test_help_shows_the_protocols_and_does_not_call_the_model_2d(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = capsys.readouterr().out
    assert all(f"  {name} " in text for name in ("passive", "fixed-end", "eccentric"))
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "2D" not in capsys.readouterr().out


def test_version_is_the_distributions():
    from importlib.metadata import version

    proc = subprocess.run([sys.executable, "-m", "fiber.cli", "--version"], capture_output=True,
                          text=True)
    assert proc.stdout.strip() == f"fiber {fiber.__version__}" == f"fiber {version('desmin-fiber')}"
