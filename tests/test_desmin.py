"""The link placement algorithm (Results, Fig 7)."""

import numpy as np
import pytest

import fiber
from fiber.model.desmin import placement_vector

R, N, SD = 10, 200, 200.0
TOTAL = (R + 1) * (N - 1)


def mask(fraction, placement, seed=0):
    return fiber.Desmin(fraction=fraction, placement=placement).mask(R, N, SD, np.random.default_rng(seed))


@pytest.mark.parametrize("placement", ["random", "ecm", "central"])
@pytest.mark.parametrize("fraction", [0.0, 0.01, 0.05, 0.25, 0.5, 0.9, 1.0])
def test_fraction_is_exact(fraction, placement):
    m = mask(fraction, placement)
    assert m.shape == (R + 1, N - 1)
    assert m.sum() == round(fraction * TOTAL)


def _ecm_share(m):
    return m[[0, -1]].sum() / m.sum()


def test_ecm_placement_prefers_ecm_links():
    shares = [_ecm_share(mask(0.01, "ecm", seed)) for seed in range(10)]
    # the ECM links fill the central 2 x 199 slots of the vector: ~68 % of draws with SD 200
    assert 0.55 < np.mean(shares) < 0.85
    assert np.mean([_ecm_share(mask(0.01, "random", s)) for s in range(10)]) < 0.35
    assert np.mean([_ecm_share(mask(0.05, "central", s)) for s in range(10)]) == 0.0


def test_central_placement_prefers_the_middle_interface():
    m = mask(0.05, "central")
    per_interface = m.sum(axis=1)
    assert per_interface.argmax() in (4, 5, 6)
    assert per_interface[[0, 1, -2, -1]].sum() == 0


def test_ecm_vector_has_ecm_links_in_the_middle():
    vec = placement_vector(TOTAL, "ecm")
    centre = vec[(TOTAL - 1) // 2 - 150:(TOTAL - 1) // 2 + 150]
    interfaces = centre // (N - 1)
    assert set(interfaces) == {0, R}


def test_placement_is_deterministic_per_seed():
    assert np.array_equal(mask(0.25, "ecm", 3), mask(0.25, "ecm", 3))
    assert not np.array_equal(mask(0.25, "ecm", 3), mask(0.25, "ecm", 4))


def test_placement_matches_literal_redraw_in_distribution():
    """Weighted successive sampling equals the paper's redraw-until-free rule in law."""
    rng = np.random.default_rng(1)
    total, count, sd = 60, 6, 10.0
    literal = np.zeros(total)
    for _ in range(3000):
        taken = set()
        while len(taken) < count:
            k = int(round(rng.normal((total - 1) / 2, sd)))
            if 0 <= k < total:
                taken.add(k)
        literal[list(taken)] += 1
    from fiber.model.desmin import draw_links
    ours = np.zeros(total)
    for s in range(3000):
        ours[draw_links(total, count, "central", sd, np.random.default_rng(s))] += 1
    assert np.abs(literal - ours).max() / 3000 < 0.04


def test_nearest_ecm_takes_exactly_the_ecm_interface_links():
    m = fiber.Desmin(fraction=2 / 11, placement="nearest_ecm").mask(R, N, SD, np.random.default_rng(0))
    assert m[[0, -1]].all() and not m[1:-1].any()
    # a fraction between whole pairs of interfaces: the ECM pair full, the next pair partly
    m = fiber.Desmin(fraction=0.25, placement="nearest_ecm").mask(R, N, SD, np.random.default_rng(0))
    per = m.sum(axis=1)
    assert m.sum() == round(0.25 * TOTAL)
    assert per[0] == per[-1] == N - 1 and per[1] + per[-2] == m.sum() - 2 * (N - 1)
    assert per[2:-2].sum() == 0


def test_rotated_columns_swap_where_along_the_fiber_the_vector_prefers():
    shape = (R + 1, N - 1)
    natural, rotated = (placement_vector(TOTAL, "ecm", shape, c) for c in ("natural", "rotated"))
    assert sorted(rotated) == list(range(TOTAL))
    mid = (TOTAL - 1) // 2

    def cols_to_end(ids):
        c = ids % (N - 1) + 1
        return np.minimum(c, N - c)

    # the middle of the natural ECM vector is next to the fiber ends, of the rotated one mid-fiber
    assert cols_to_end(natural[mid - 2:mid + 3]).max() <= 3
    assert cols_to_end(rotated[mid - 2:mid + 3]).min() >= N // 2 - 3
    assert np.array_equal(placement_vector(TOTAL, "ecm"), natural)  # the default is unchanged
    # a narrow draw (SD 50, the plausible minimum) then lands where the vector's middle is
    near = [fiber.Desmin(fraction=0.01, placement="ecm").mask(R, N, 50.0, np.random.default_rng(s), c)
            for s in range(5) for c in ("natural", "rotated")]
    d = [np.median(cols_to_end(np.flatnonzero(m.ravel()))) for m in near]
    assert max(d[0::2]) < 50 < min(d[1::2])
