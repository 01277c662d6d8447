"""The ``fiber`` command line: run one simulation, summarise or animate results, list parameters."""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings

from fiber._version import __version__
from fiber.errors import ParameterError, SimulationError, StepSizeWarning
from fiber.model.desmin import Desmin
from fiber.model.params import Params, units
from fiber.model.plausibility import PlausibilityWarning, parameter_warnings, plausible_range
from fiber.model.protocols import Eccentric, FixedEnd, PassiveStretch
from fiber.run.result import read_metadata
from fiber.run.simulation import simulate

PROTOCOLS = {"passive": PassiveStretch, "fixed-end": FixedEnd, "eccentric": Eccentric}


def _assignments(pairs: list[str], what: str) -> dict[str, str]:
    out = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name:
            raise ParameterError(f"{what}: expected NAME=VALUE (got {pair!r})")
        if name in out and out[name] != value:
            raise ParameterError(
                f"{what} {name}: given twice with different values ({out[name]!r} and {value!r}); "
                "give it once")
        out[name] = value
    return out


# Options that are shorthands for a parameter: giving both with different values is an error.
SHORTHANDS = {"myofibrils": "n_myofibrils", "sarcomeres": "n_sarcomeres", "geometry": "geometry"}


def _protocol_help() -> str:
    """One line per protocol for `fiber run --help`, with the defaults of its class."""
    p, f, e = PassiveStretch(), FixedEnd(), Eccentric()
    lines = {
        "passive": f"stretch the relaxed fiber from SL {p.sl_start_um:g} to {p.sl_end_um:g} um "
                   f"at {p.grip_speed_mm_per_s:g} mm/s (Fig 4)",
        "fixed-end": f"stretch to SL {f.sl_activation_um:g} um, hold the grips and activate for "
                     f"{f.activation_duration_s:g} s (Figs 5-7)",
        "eccentric": f"{e.n_contractions} lengthening contractions, {100 * e.strain:g} % at "
                     f"{e.speed_L_per_s:g} L/s from SL {e.sl_activation_um:g} um (docs M-20)",
    }
    return "protocols (defaults; change them with --protocol-param):\n" + "\n".join(
        f"  {name:<10} {text}" for name, text in lines.items())


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="fiber", description=(
        "Finite-element muscle-fiber model of Meyer et al. (2010), Biophys J 98:258: Hill-type "
        "sarcomeres in series and in parallel, coupled laterally by desmin, as the paper's "
        "planar sheet or a 3D hexagonal bundle."))
    ap.add_argument("--version", action="version", version=f"fiber {__version__}",
                    help="print the package version and exit")
    sub = ap.add_subparsers(dest="command", required=True)

    run = sub.add_parser(
        "run", help="simulate one protocol and write a Parquet result",
        description="Simulate one protocol and write a Parquet result; print its summary as JSON.",
        epilog=_protocol_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("protocol", choices=sorted(PROTOCOLS),
                     help="passive | fixed-end | eccentric (described below)")
    run.add_argument("--out", required=True, help="result file (.parquet); required")
    run.add_argument("--myofibrils", type=int,
                     help="myofibrils in parallel (default 10, or n_myofibrils of --param)")
    run.add_argument("--sarcomeres", type=int,
                     help="sarcomeres in series (default 200, or n_sarcomeres of --param)")
    run.add_argument("--geometry", help="planar (the paper's sheet, default) | hexagonal (3D bundle)")
    run.add_argument("--desmin", default="wt",
                     help="wt (every link) | null (none) | a fraction of the links in [0, 1] "
                     "(default wt)")
    run.add_argument("--placement", default="random",
                     help="where a fraction of desmin goes: random | ecm | central | nearest_ecm "
                     "(default random; docs M-11, M-18)")
    run.add_argument("--seed", type=int, default=0,
                     help="seed of everything random: lambda variation and link placement "
                     "(default 0)")
    run.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                     help="override a model parameter (see `fiber params`); repeatable "
                     "(default: none)")
    run.add_argument("--protocol-param", action="append", default=[], metavar="NAME=VALUE",
                     help="override a protocol field, e.g. sl_activation_um=2.6; repeatable "
                     "(default: none)")
    run.add_argument("--integrator", default="default",
                     help="default (adaptive BDF2) | paper (the paper's velocity-then-position "
                     "scheme at 0.01 ms) (default default)")
    run.add_argument("--linear-solver", help="default integrator's linear solve: auto (by size, "
                     "default) | banded | pcg | mg")
    run.add_argument("--no-progress", action="store_true",
                     help="no progress bar (default: a bar when stderr is a terminal)")
    run.add_argument("--positions", action="store_true",
                     help="also store every node's position at the stagger samples "
                     "(for `fiber animate`; default off)")

    summ = sub.add_parser("summary", help="print a result's summary as one JSON object")
    summ.add_argument("path", help="a result file written by `fiber run`")

    anim = sub.add_parser("animate",
                          help="animate the Z-disks of runs written with `fiber run --positions`")
    anim.add_argument("runs", nargs="+", metavar="RUN.parquet", help="run files, side by side")
    anim.add_argument("--out", required=True, help="animation file: .gif, or .mp4 (needs ffmpeg)")
    anim.add_argument("--fps", type=float, default=5.0,
                      help="frames (samples) per second (default 5)")
    anim.add_argument("--label", action="append", metavar="TEXT",
                      help="panel title, once per run in order (default: desmin condition, seed)")
    anim.add_argument("--xlim", type=float, nargs=2, metavar=("MIN_UM", "MAX_UM"),
                      help="position range shown [um] (default: the whole fiber)")
    anim.add_argument("--zoom-ends", type=int, nargs="?", const=10, metavar="N",
                      help="show the first and last N sarcomeres (default 10), not the whole fiber")
    anim.add_argument("--rows", default="axis", choices=["axis", "all"],
                      help="hexagonal bundle: its slice through the axis (default) or every "
                      "row, ordered by y")
    anim.add_argument("--dpi", type=int, default=100, help="resolution (default 100)")

    par = sub.add_parser("params", help="print the default parameter set with units")
    par.add_argument("--json", action="store_true", help="JSON instead of a table (default off)")
    return ap


def _run(args) -> int:
    overrides = _assignments(args.param, "--param")
    for option, field in SHORTHANDS.items():
        value = getattr(args, option)
        if value is None:
            continue
        if field in overrides and overrides[field] != str(value):
            raise ParameterError(
                f"--{option} {value} conflicts with --param {field}={overrides[field]}; give one of them")
        overrides[field] = value
    params = Params.create(**overrides)
    protocol = PROTOCOLS[args.protocol].create(**_assignments(args.protocol_param, "--protocol-param"))
    desmin = Desmin.parse(args.desmin, args.placement)
    if not args.out.endswith(".parquet"):
        raise ParameterError(f"--out: expected a .parquet path (got {args.out!r})")
    options = {}
    if args.linear_solver is not None:
        if args.integrator != "default":
            raise ParameterError(f"--linear-solver: only the default integrator has one "
                                 f"(got --integrator {args.integrator})")
        options["linear_solver"] = args.linear_solver
    progress = not args.no_progress and sys.stderr.isatty()
    early = parameter_warnings(params)
    for message in early:  # before the work, so a long run can be stopped
        print(f"fiber: warning: {message}", file=sys.stderr)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)  # printed below, one line each
        # a collapsing step size is said while the run goes on, so that it can be stopped
        warnings.simplefilter("always", StepSizeWarning)
        warnings.showwarning = _print_warning
        result = simulate(protocol, params, desmin, seed=args.seed, integrator=args.integrator,
                          progress=progress, record_positions=args.positions, **options)
    for message in result.summary["warnings"][len(early):]:  # the result's own findings
        print(f"fiber: warning: {message}", file=sys.stderr)
    try:
        result.to_parquet(args.out)
    except OSError as exc:
        raise OSError(f"could not write the result to {args.out}: {exc.strerror or exc}; no "
                      "file was left there. Free some space, or give another --out") from None
    print(json.dumps(_summary(result.summary)))
    return 0


def _print_warning(message, category, *args, **kwargs) -> None:
    print(f"fiber: warning: {message}", file=sys.stderr, flush=True)


def _animate(args) -> int:
    from fiber.run import animation  # matplotlib only for this command

    animation.check_suffix(args.out)
    runs = [animation.load(path) for path in args.runs]  # every file checked before drawing
    path = animation.animate(runs, args.out, labels=args.label, fps=args.fps, xlim_um=args.xlim,
                             zoom_ends=args.zoom_ends, rows=args.rows, dpi=args.dpi)
    print(path)
    return 0


def _summary(summary: dict) -> dict:
    keys = ["protocol", "desmin", "seed", "fixed_end_stress_kPa", "final_mean_stagger_um", "wall_s"]
    head = {k: summary[k] for k in keys if k in summary}
    return {**head, **{k: v for k, v in summary.items() if k not in head}}


def _params(args) -> int:
    defaults = Params().model_dump()
    ranges = {k: plausible_range(k) for k in defaults}
    if args.json:
        print(json.dumps({k: {"value": v, "description": units()[k],
                              "plausible": list(ranges[k][:2]) if ranges[k] else None,
                              "plausible_basis": ranges[k][2] if ranges[k] else None}
                          for k, v in defaults.items()}, indent=2))
        return 0
    width = max(map(len, defaults))
    shown = {k: f"{r[0]:g} - {r[1]:g}" if r else "" for k, r in ranges.items()}
    print(f"{'parameter':<{width}}  {'default':>10}  {'plausible':>13}  description [units] (docs/reference/model/)")
    for name, value in defaults.items():
        print(f"{name:<{width}}  {value!s:>10}  {shown[name]:>13}  {units()[name]}")
    return 0


def _command(args) -> int:
    if args.command == "run":
        return _run(args)
    if args.command == "summary":
        print(json.dumps(_summary(read_metadata(args.path)["summary"])))
        return 0
    if args.command == "animate":
        return _animate(args)
    return _params(args)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        code = _command(args)
        # a reader that has left shows here, where it is handled, not in the flush at exit
        sys.stdout.flush()
        return code
    except ParameterError as exc:
        print(f"fiber: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C: a result is written only once complete, so none is left
        print("fiber: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `fiber params | head`: the reader left, nothing is wrong
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except SimulationError as exc:
        print(f"fiber: simulation failed, no result written: {exc}", file=sys.stderr)
        return 3
    except (OSError, ValueError) as exc:
        print(f"fiber: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
