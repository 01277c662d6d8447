import importlib.util
from pathlib import Path

import pytest

import fiber

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

# The longest files first: under pytest-xdist's --dist loadfile every file runs on one worker,
# in collection order, and a long file dispatched last would leave the other worker idle.
LONGEST_FIRST = ("test_workflow.py", "test_numerics.py", "test_global_sensitivity.py",
                 "test_slurm.py", "test_scale.py", "test_eccentric_study.py", "test_warmup.py",
                 "test_provenance.py", "test_hexagonal.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the rest in order


@pytest.fixture(scope="session")
def small_params():
    """A 4 x 20 fiber: every mechanism of the 10 x 200 model at a fraction of the cost."""
    return fiber.Params(n_myofibrils=4, n_sarcomeres=20)


@pytest.fixture(scope="session")
def short_fixed_end():
    return fiber.FixedEnd(activation_duration_s=0.5)


@pytest.fixture(scope="session")
def benchmark_script():
    """Loads ``benchmarks/<name>.py`` as a module (the scripts are not part of the package)."""

    def load(name):
        spec = importlib.util.spec_from_file_location(f"benchmark_{name}", BENCHMARKS / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    return load
