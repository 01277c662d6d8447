"""The fiber mesh and its cross-section geometries (planar sheet, hexagonal bundle)."""

from fiber.mesh.build import (
    InitialState,
    Links,
    Mesh,
    build,
    build_fiber,
    initial_lengths,
    lattice_links,
    lattice_of,
)
from fiber.mesh.hexagonal import hexagonal_lattice
from fiber.mesh.lattice import Lattice
from fiber.mesh.planar import planar_lattice

__all__ = ["InitialState", "Lattice", "Links", "Mesh", "build", "build_fiber", "hexagonal_lattice",
           "initial_lengths", "lattice_links", "lattice_of", "planar_lattice"]
