"""Which desmin links exist: wild type, null, and partial masks placed as in the paper.

Candidate links join laterally adjacent nodes of neighbouring rows at the interior Z-disk
columns 1..N-1 (the end Z-disks are held by the tendon). In the planar sheet the candidate
pairs of rows are the R+1 interfaces between ECM row 0, myofibrils 1..R and ECM row R+1:
(R+1) x (N-1) links (11 x 199 in the paper); a hexagonal bundle has its own pairs
(:class:`fiber.mesh.Lattice`), ordered the same way: distance from the ECM rising from both
ends of the list to its middle (M-19). Link ``id = pair * (N-1) + (column - 1)``.

Placement (Results, Fig 7; M-11): the ids are arranged in a vector with the
preferred links in its middle; indices are drawn from a normal distribution centred on the
middle with SD ``placement_sd_links`` and redrawn when taken or out of range.
- ``central``: the natural order, so the interfaces farthest from the ECM are in the middle;
- ``ecm``: the natural order rotated by half its length, so the two ECM interfaces meet in
  the middle, flanked by the interfaces next to them;
- ``random``: uniform without replacement;
- ``nearest_ecm``: no draw: the links nearest the ECM first, whole rings of equal distance at
  a time (the two ECM interfaces, then the two next to them, ...), a partly filled ring drawn
  uniformly.
  At ``fraction = 2 / (R + 1)`` these are exactly the ECM-interface links (the Discussion's
  "until all are present (~20 % desmin)"; M-18).

``columns`` (``Params.placement_columns``, M-18) is how ids run within an interface, which the
paper leaves open: ``"natural"`` (column 1 first), so the middle of the ``ecm`` vector holds ECM
links next to the fiber ends and that of the ``central`` vector mid-fiber links; ``"rotated"``
(each interface's columns rolled by half), which swaps the two: ECM links mid-fiber, central
links near the ends. With the SD of 200 the draw still spreads along the whole interface.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from fiber.errors import ParameterError

Placement = Literal["random", "ecm", "central", "nearest_ecm"]
Columns = Literal["natural", "rotated"]


def condition_label(fraction: float, placement: str) -> str:
    """The name of a desmin condition in tables, folders and reports: ``wt`` (all links),
    ``null`` (none), else ``<fraction>-<placement>`` such as ``0.1-ecm``."""
    if fraction == 1.0:
        return "wt"
    if fraction == 0.0:
        return "null"
    return f"{fraction:g}-{placement}"


class Desmin(BaseModel):
    """Desmin content of a fiber: ``fraction`` of all candidate links, placed by ``placement``."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    fraction: float = Field(1.0, ge=0.0, le=1.0, description="fraction of candidate links present [0-1]")
    placement: Placement = Field("random", description="random | ecm | central | nearest_ecm "
                                 "(ignored at 0 and 1)")

    @classmethod
    def create(cls, **values) -> Desmin:
        try:
            return cls(**values)
        except ValidationError as exc:
            raise ParameterError.from_pydantic(exc, "desmin") from None

    @classmethod
    def parse(cls, text: str, placement: str = "random") -> Desmin:
        """``wt`` | ``null`` | a fraction in [0, 1], as on the command line."""
        key = text.strip().lower()
        if key in ("wt", "wild-type", "wildtype"):
            return cls.create(fraction=1.0, placement=placement)
        if key == "null":
            return cls.create(fraction=0.0, placement=placement)
        try:
            value = float(key)
        except ValueError:
            raise ParameterError(
                f"desmin 'fraction': expected wt, null or a number in [0, 1] (got {text!r})") from None
        return cls.create(fraction=value, placement=placement)

    @classmethod
    def coerce(cls, value: Desmin | str | float | None, argument: str = "desmin") -> Desmin:
        """A :class:`Desmin`, ``"wt"``/``"null"`` or a fraction (as :meth:`parse`); ``None`` is
        wild type. Anything else is a :class:`TypeError` naming ``argument``."""
        if value is None:
            return cls()
        if isinstance(value, Desmin):
            return value
        if isinstance(value, str):
            return cls.parse(value)
        if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
            return cls.create(fraction=float(value))
        raise TypeError(f"{argument}: expected a fiber.Desmin, 'wt', 'null' or a fraction in "
                        f"[0, 1] (got {type(value).__name__} {value!r})")

    @property
    def label(self) -> str:
        return condition_label(self.fraction, self.placement)

    def mask(self, n_myofibrils: int, n_sarcomeres: int, sd_links: float,
             rng: np.random.Generator, columns: Columns = "natural") -> np.ndarray:
        """Boolean array (interfaces R+1, interior columns N-1) of the planar sheet."""
        return self.mask_for(planar_pair_distance(n_myofibrils), n_sarcomeres, sd_links, rng,
                             columns)

    def mask_for(self, pair_distance: np.ndarray, n_sarcomeres: int, sd_links: float,
                 rng: np.random.Generator, columns: Columns = "natural") -> np.ndarray:
        """Boolean array (candidate pairs, interior columns N-1): which links exist.

        ``pair_distance`` is each candidate pair's distance from the ECM, the pairs in the
        order of the placement vector (``Lattice.pairs``; M-11, M-19).
        """
        pair_distance = np.asarray(pair_distance, float)
        shape = (pair_distance.size, n_sarcomeres - 1)
        total = shape[0] * shape[1]
        count = int(round(self.fraction * total))
        chosen = np.zeros(total, bool)
        if count == total:
            chosen[:] = True
        elif count > 0:
            chosen[draw_links(total, count, self.placement, sd_links, rng, shape, columns,
                              pair_distance)] = True
        return chosen.reshape(shape)


def planar_pair_distance(n_myofibrils: int) -> np.ndarray:
    """Distance from the ECM of the planar sheet's R+1 interfaces, as :mod:`fiber.mesh.planar`
    gives them (the mean of its two rows' distances): 0.5 for the two ECM interfaces, 1.5 for
    the next two, ..."""
    rows = np.arange(n_myofibrils + 2)
    d = np.minimum(rows, n_myofibrils + 1 - rows)
    return 0.5 * (d[:-1] + d[1:])


def placement_vector(total: int, placement: Placement, shape: tuple[int, int] | None = None,
                     columns: Columns = "natural") -> np.ndarray:
    """Link ids in the order of the paper's placement vector (preferred ids in the middle)."""
    natural = np.arange(total)
    if columns == "rotated":
        if shape is None or shape[0] * shape[1] != total:
            raise ValueError("placement columns 'rotated' needs the link array's shape")
        natural = np.roll(natural.reshape(shape), shape[1] // 2, axis=1).ravel()
    if placement == "ecm":
        return np.roll(natural, total // 2)
    return natural


def _nearest_ecm(count: int, shape: tuple[int, int], pair_distance: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
    d = np.repeat(pair_distance, shape[1])
    order = np.argsort(d, kind="stable")
    cut = d[order[count - 1]]          # the ring the last chosen link belongs to
    full = order[d[order] < cut]
    ring = order[d[order] == cut]
    rest = count - full.size
    part = ring if rest == ring.size else rng.choice(ring, size=rest, replace=False)
    return np.sort(np.concatenate([full, part]))


def draw_links(total: int, count: int, placement: Placement, sd_links: float,
               rng: np.random.Generator, shape: tuple[int, int] | None = None,
               columns: Columns = "natural", pair_distance: np.ndarray | None = None) -> np.ndarray:
    """Ids of ``count`` distinct links chosen by the placement algorithm (``pair_distance``:
    per candidate pair, for ``nearest_ecm``; default the planar sheet's)."""
    if placement == "random":
        return np.sort(rng.choice(total, size=count, replace=False))
    if placement == "nearest_ecm":
        if shape is None:
            raise ValueError("placement 'nearest_ecm' needs the link array's shape")
        if pair_distance is None:
            pair_distance = planar_pair_distance(shape[0] - 1)
        return _nearest_ecm(count, shape, pair_distance, rng)
    vector = placement_vector(total, placement, shape, columns)
    z = (np.arange(total) - (total - 1) / 2.0) / sd_links
    # key = log(u) / w with w = exp(-z^2/2): the `count` largest keys are a weighted
    # sample without replacement, identical in law to redraw-until-free.
    with np.errstate(over="ignore"):  # far tails: weight 0 (key -inf), never drawn
        keys = np.log(rng.random(total)) * np.exp(0.5 * z * z)
    slots = np.argpartition(-keys, count - 1)[:count]
    return np.sort(vector[slots])
