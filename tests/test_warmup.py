"""fiber.numerics.warmup compiles every kernel a simulation runs, in a process without pandas."""

import json
import os
import subprocess
import sys
import textwrap

import pytest
from jit_stats import CACHE_STATS

import fiber

CHECK = textwrap.dedent("""
    import fiber
    small = fiber.Params(n_myofibrils=3, n_sarcomeres=10)
    for integrator in ("default", "paper"):
        for fraction in (1.0, 0.0):
            desmin = fiber.Desmin(fraction=fraction)
            fiber.simulate(fiber.FixedEnd(activation_duration_s=0.02), small, desmin, seed=1,
                           integrator=integrator)
            fiber.simulate(fiber.PassiveStretch(sl_end_um=2.4), small, desmin, seed=1,
                           integrator=integrator)
    fiber.simulate(fiber.Eccentric(n_contractions=1, rest_s=0.1), small, fiber.Desmin(), seed=1)
    fiber.simulate(fiber.FixedEnd(activation_duration_s=0.02), small, fiber.Desmin(), seed=1,
                   linear_solver="pcg")
    hexagonal = fiber.Params(geometry="hexagonal", n_myofibrils=7, n_sarcomeres=10)
    fiber.simulate(fiber.FixedEnd(activation_duration_s=0.02), hexagonal, fiber.Desmin(), seed=1,
                   linear_solver="mg")
""") + CACHE_STATS


# The banded warm-up compiles one specialization of the Newton loop and no CG solve; the full
# one adds one specialization each for CG with the row blocks (pcg) and with the V-cycle (mg).
# It also records what else numba compiles on the way: no kernel may format an error message,
# whose string code costs seconds of every cold compile (fiber.numerics.linalg.vectors.copy_into).
WARM = textwrap.dedent("""
    import json, sys
    from numba.core import event
    import fiber.numerics.warmup as w
    from fiber.numerics.linalg import cg
    from fiber.numerics.solvers import explicit, implicit
    compiled_by_numba = set()
    class Record(event.Listener):
        def on_start(self, ev):
            pass
        def on_end(self, ev):
            f = getattr(ev.data.get("dispatcher"), "py_func", None)
            if f is not None:
                compiled_by_numba.add(f.__module__ + "." + f.__qualname__)
    event.register("numba:compile", Record())
    def compiled():
        return [len(implicit._advance.overloads), len(cg.cg.overloads),
                len(explicit._steps.overloads)]
    w.compile_kernels(sparse=False, integrators=["default"])
    default_only = compiled()
    w.compile_kernels(sparse=False)
    banded_only = compiled()
    w.compile_kernels()
    print(json.dumps({"default_only": default_only, "banded_only": banded_only, "all": compiled(),
                      "postprocessing": sorted({"pandas", "pyarrow"} & set(sys.modules)),
                      "string_code": sorted(name for name in compiled_by_numba
                                            if "shape_context" in name or ".unicode." in name)}))
""")


def _python(code, cache_dir):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.slow
def test_after_the_warmup_no_simulation_compiles(tmp_path):
    """In a fresh numba cache: the warm-up imports neither pandas nor pyarrow, without the
    sparse solvers it compiles none of their code, for the default integrator alone none of the
    paper scheme's, no kernel of any path compiles string formatting, and afterwards
    simulations of every protocol, integrator, linear solver and geometry only load cached
    kernels: every package kernel they dispatch is a cache hit, none a miss (a kernel the
    warm-up did not compile would be a miss; in a cold cache all are, checked when this test
    was written, and left out since it costs a second full compile)."""
    warm = _python(WARM, tmp_path)
    assert json.loads(warm) == {"default_only": [1, 0, 0], "banded_only": [1, 0, 1],
                                "all": [3, 2, 1], "postprocessing": [], "string_code": []}
    after = json.loads(_python(CHECK, tmp_path))
    assert after["misses"] == {} and after["hits"] >= 5


def test_an_unknown_integrator_is_refused_before_any_compile():
    from fiber.numerics.warmup import compile_kernels
    with pytest.raises(ValueError, match=r"integrators: \['rk4'\]; allowed: default, paper"):
        compile_kernels(integrators=["rk4"])
    with pytest.raises(ValueError, match="none given"):
        compile_kernels(integrators=[])
    done = subprocess.run([sys.executable, "-m", "fiber.numerics.warmup", "--integrator", "rk4"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "invalid choice: 'rk4'" in done.stderr
    assert "Traceback" not in done.stderr


def test_only_cross_sections_beyond_the_band_need_the_sparse_kernels():
    from fiber.numerics.warmup import needs_sparse
    assert not needs_sparse([fiber.Params(), fiber.Params(n_myofibrils=20, n_sarcomeres=400)])
    assert needs_sparse([fiber.Params(), fiber.Params(geometry="hexagonal", n_myofibrils=37)])
