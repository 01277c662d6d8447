"""Which desmin links exist: wild type, null, and partial masks placed as in the paper.

Candidate links join laterally adjacent nodes of neighbouring rows at the interior Z-disk
columns 1..N-1 (the end Z-disks are held by the tendon), across the R+1 interfaces between
ECM row 0, myofibrils 1..R and ECM row R+1: (R+1) x (N-1) links (11 x 199 in the paper).
Link ``id = interface * (N-1) + (column - 1)``.

Placement (Results, Fig 7; docs/model.md M-11): the ids are arranged in a vector with the
preferred links in its middle; indices are drawn from a normal distribution centred on the
middle with SD ``placement_sd_links`` and redrawn when taken or out of range.
- ``central``: the natural order, so the interfaces farthest from the ECM are in the middle;
- ``ecm``: the natural order rotated by half its length, so the two ECM interfaces meet in
  the middle, flanked by the interfaces next to them;
- ``random``: uniform without replacement.
Drawing with redraws is exactly successive sampling without replacement with weights equal
to the normal density of each index; it is computed that way (Efraimidis-Spirakis keys),
which stays fast at 90 % where literal redrawing needs ~1e8 draws.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import ParameterError

Placement = Literal["random", "ecm", "central"]


class Desmin(BaseModel):
    """Desmin content of a fiber: ``fraction`` of all candidate links, placed by ``placement``."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    fraction: float = Field(1.0, ge=0.0, le=1.0, description="fraction of candidate links present [0-1]")
    placement: Placement = Field("random", description="random | ecm | central (ignored at 0 and 1)")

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

    @property
    def label(self) -> str:
        if self.fraction == 1.0:
            return "wt"
        if self.fraction == 0.0:
            return "null"
        return f"{self.fraction:g}-{self.placement}"

    def mask(self, n_myofibrils: int, n_sarcomeres: int, sd_links: float,
             rng: np.random.Generator) -> np.ndarray:
        """Boolean array (interfaces R+1, interior columns N-1): which links exist."""
        shape = (n_myofibrils + 1, n_sarcomeres - 1)
        total = shape[0] * shape[1]
        count = int(round(self.fraction * total))
        chosen = np.zeros(total, bool)
        if count == total:
            chosen[:] = True
        elif count > 0:
            chosen[draw_links(total, count, self.placement, sd_links, rng)] = True
        return chosen.reshape(shape)


def placement_vector(total: int, placement: Placement) -> np.ndarray:
    """Link ids in the order of the paper's placement vector (preferred ids in the middle)."""
    natural = np.arange(total)
    if placement == "ecm":
        return np.roll(natural, total // 2)
    return natural


def draw_links(total: int, count: int, placement: Placement, sd_links: float,
               rng: np.random.Generator) -> np.ndarray:
    """Ids of ``count`` distinct links chosen by the placement algorithm."""
    if placement == "random":
        return np.sort(rng.choice(total, size=count, replace=False))
    vector = placement_vector(total, placement)
    z = (np.arange(total) - (total - 1) / 2.0) / sd_links
    # key = log(u) / w with w = exp(-z^2/2): the `count` largest keys are a weighted
    # sample without replacement, identical in law to redraw-until-free.
    keys = np.log(rng.random(total)) * np.exp(0.5 * z * z)
    slots = np.argpartition(-keys, count - 1)[:count]
    return np.sort(vector[slots])
