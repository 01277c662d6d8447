"""The fiber mesh: rows of series elements between two grips, lateral desmin links.

The cross-section (:class:`~fiber.mesh.lattice.Lattice`: the paper's planar sheet or a
hexagonal bundle) says which rows are myofibrils and which ECM, and which pairs of rows desmin
may join. Each row has N+1 nodes (Z-disks ``j = 0..N``) joined by N body elements, and a
tendon element from each end node to its grip. Node ``(r, j)`` has flat index
``j * nrow + r``, so lateral links are less than ``nrow`` apart and longitudinal neighbours
``nrow`` apart: the nodal system is banded with bandwidth ``nrow``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from fiber.mesh.hexagonal import hexagonal_lattice
from fiber.mesh.lattice import Lattice
from fiber.mesh.planar import planar_lattice
from fiber.model.params import Derived, Params

if TYPE_CHECKING:
    from fiber.model.desmin import Desmin


class Links(NamedTuple):
    a: np.ndarray      # flat node index, a < b
    b: np.ndarray
    k: np.ndarray      # spring constant of the filament [nN/um]
    rest: np.ndarray   # unstretched length L of Eq 1 [um]
    offset: np.ndarray  # longitudinal offset X_b - X_a at which the link is lateral [um]


class Mesh(NamedTuple):
    """Everything the kernels need, as plain arrays (internal units: um, s, nN)."""

    nrow: int
    n_elem: int
    p: np.ndarray        # (nrow, N) Eq 3 scale of every body element [nN]
    lam: np.ndarray      # (nrow, N) Eq 3 length constant [um]
    m: np.ndarray        # (nrow,) Eq 3 reference length [um]
    c: np.ndarray        # (nrow,) viscosity coefficient of a body element [nN s/um]
    lin_k: np.ndarray    # (nrow,) linear (Hookean) stiffness of a body element [nN/um] (M-7)
    lin_rest: np.ndarray  # (nrow, N) rest length of the linear part [um]
    ce_row: np.ndarray   # (nrow,) myofibril index 0..R-1 of an active row, -1 for ECM
    t_k: np.ndarray      # (nrow,) tendon stiffness [nN/um]
    t_rest: np.ndarray   # (nrow,) tendon rest length [um]
    t_c: np.ndarray      # (nrow,) tendon viscosity coefficient [nN s/um]
    links: Links
    p0: float            # CE isometric force [nN]
    s: float             # SE stiffness [nN/um]
    vmax: float          # [um/s]
    hill_a: float
    g_max: float
    kappa: float         # lengthening FV shape (M-2)
    lt_x: np.ndarray
    lt_y: np.ndarray
    tau_act: float       # Eq 9 [s]
    tau_relax: float     # relaxation time constant after stimulation ends [s] (M-21)


class InitialState(NamedTuple):
    x: np.ndarray        # (nrow, N+1) node positions [um]
    grips: np.ndarray    # (2,) left and right grip positions [um]
    sl: np.ndarray       # (N,) Eq 8 initial element lengths (same in every row) [um]

    def state(self, n_myofibrils: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fresh copies of what the integrators step: node positions flat (index
        ``j * nrow + r``) [um], CE lengths (R*N,) starting at the element lengths [um], grips [um]."""
        return self.x.T.ravel().copy(), np.tile(self.sl, n_myofibrils), self.grips.copy()


def initial_lengths(n_sarcomeres: int, mean_sl_um: float, range_um: float) -> np.ndarray:
    """Eq 8 mirrored about the centre: SL_i = mu - delta exp(-40 i / N_half), i from the end."""
    j = np.arange(n_sarcomeres)
    i = np.minimum(j, n_sarcomeres - 1 - j)
    return mean_sl_um - range_um * np.exp(-40.0 * i / (n_sarcomeres / 2.0))


def lattice_links(lattice: Lattice, n_sarcomeres: int, mask: np.ndarray, k: float,
                  rest: float) -> Links:
    """Links present in ``mask`` (candidate pairs x interior Z-disk columns 1..N-1)."""
    pair, col = np.nonzero(mask)
    base = (col + 1) * lattice.nrow
    rows = lattice.pairs[pair]
    n = pair.size
    return Links(a=(base + rows[:, 0]).astype(np.int64), b=(base + rows[:, 1]).astype(np.int64),
                 k=np.full(n, k), rest=np.full(n, rest), offset=np.zeros(n))


def build(params: Params, mask: np.ndarray, mean_sl_um: float, rng: np.random.Generator,
          lattice: Lattice | None = None) -> tuple[Mesh, InitialState]:
    """The fiber's mesh, in static equilibrium at mean SL ``mean_sl_um`` (Simulations).

    Every element of a row starts at the same passive tension: p_ij is scaled so Eq 3 gives
    the row's nominal tension at its Eq 8 length (Fig 3 inset); ECM rows get the same length
    distribution so desmin starts lateral and unloaded (M-6, M-12). ``lattice``
    is the cross-section (default: the one ``params.geometry`` names).
    """
    d: Derived = params.derived()
    lattice = lattice if lattice is not None else lattice_of(params)
    R, N = lattice.n_myofibrils, params.n_sarcomeres
    nrow = lattice.nrow
    if mask.shape != (lattice.n_pairs, N - 1):
        raise ValueError(f"desmin mask shape {mask.shape} != {(lattice.n_pairs, N - 1)}")
    sl0 = initial_lengths(N, mean_sl_um, params.sl_range_um)

    is_ecm = np.zeros(nrow, bool)
    is_ecm[lattice.ecm_rows] = True
    myo = lattice.myofibril_rows
    # ECM constants are per unit of the planar strip's area; a ring's rows scale by their own
    # (exactly 1 for the planar sheet)
    area_scale = np.ones(nrow)
    area_scale[lattice.ecm_rows] = lattice.ecm_area_um2 / d.area_ecm_um2
    lam = np.full((nrow, N), params.passive_lambda_um)
    spread = rng.uniform(-1.0, 1.0, size=(R, N))  # M-6: 5 % uniform variation of lambda
    lam[myo] *= 1.0 + params.lambda_variation * spread
    lam[is_ecm] = params.ecm_lambda_um
    m = np.where(is_ecm, params.ecm_sl_max_um, params.passive_m_um)
    linear_ecm = params.ecm_model == "linear"
    # M-7: a Hookean ECM is stress-free at its initial (Eq 8) length and has no exponential part
    p_nominal = np.where(is_ecm, (0.0 if linear_ecm else d.p_ecm_nN) * area_scale, d.p_myofibril_nN)
    lam_nominal = np.where(is_ecm, params.ecm_lambda_um, params.passive_lambda_um)
    row_tension = p_nominal * np.exp((mean_sl_um - m) / lam_nominal)
    p = row_tension[:, None] * np.exp(-(sl0[None, :] - m[:, None]) / lam)

    t_k = np.where(is_ecm, d.k_tendon_ecm_nN_per_um * area_scale, d.k_tendon_nN_per_um)
    t_c = np.where(is_ecm, d.c_tendon_ecm_nNs_per_um * area_scale, d.c_tendon_nNs_per_um)
    # Each tendon is pre-stretched to carry its row's tension at the same current length,
    # so all rows span the same grip-to-grip distance and the start is an exact equilibrium.
    t_len = params.tendon_length_um
    t_rest = t_len - row_tension / t_k
    ce_row = np.full(nrow, -1, np.int64)
    ce_row[myo] = np.arange(R)

    x_row = t_len + np.concatenate([[0.0], np.cumsum(sl0)])
    x = np.repeat(x_row[None, :], nrow, axis=0)
    grips = np.array([0.0, x_row[-1] + t_len])

    mesh = Mesh(
        nrow=nrow, n_elem=N, p=p, lam=lam, m=m.astype(float),
        c=np.where(is_ecm, d.c_ecm_nNs_per_um * area_scale, d.c_myofibril_nNs_per_um),
        lin_k=np.where(is_ecm & linear_ecm, d.k_ecm_linear_nN_per_um * area_scale, 0.0),
        lin_rest=np.repeat(sl0[None, :], nrow, axis=0),
        ce_row=ce_row, t_k=t_k, t_rest=t_rest, t_c=t_c,
        links=lattice_links(lattice, N, mask, d.k_desmin_nN_per_um, d.desmin_rest_um),
        p0=d.p0_nN, s=d.se_stiffness_nN_per_um, vmax=d.vmax_um_per_s,
        hill_a=params.hill_a_over_p0, g_max=params.fv_lengthening_max,
        kappa=d.fv_kappa,
        lt_x=np.array(d.lt_points_um), lt_y=np.array(d.lt_values),
        tau_act=params.activation_time_constant_s,
        tau_relax=params.relaxation_time_constant_s,
    )
    return mesh, InitialState(x=x, grips=grips, sl=sl0)


def build_fiber(params: Params, desmin: Desmin, seed: int, mean_sl_um: float,
                lattice: Lattice | None = None) -> tuple[Mesh, InitialState, np.ndarray]:
    """The fiber of ``seed``: its mesh, initial state and desmin mask (candidate pairs x
    interior columns).

    The lambda variation and the link placement draw from independent streams of ``seed``, so
    fibers of one seed are identical across desmin conditions.
    """
    fiber_rng, desmin_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    lattice = lattice if lattice is not None else lattice_of(params)
    mask = desmin.mask_for(lattice.pair_distance, params.n_sarcomeres, params.placement_sd_links,
                           desmin_rng, params.placement_columns)
    mesh, init = build(params, mask, mean_sl_um, fiber_rng, lattice)
    return mesh, init, mask


def lattice_of(params: Params) -> Lattice:
    """The cross-section ``params.geometry`` names, myofibrils one diameter plus one desmin rest
    length apart (Eq 1)."""
    d = params.derived()
    pitch = params.myofibril_diameter_um + d.desmin_rest_um
    if params.geometry == "hexagonal":
        return hexagonal_lattice(params.n_myofibrils, pitch, params.endomysium_thickness_um)
    return planar_lattice(params.n_myofibrils, pitch, d.area_ecm_um2)
