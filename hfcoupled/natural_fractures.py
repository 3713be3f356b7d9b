"""Natural fractures: pre-existing flaws given as polylines, seeded as damage or as weak bands.

A natural fracture (a joint, a cemented or healed vein, a bedding flaw) is a polyline
[[x, y], ...] (m). Its segments are embedded as edges of the mesh (:mod:`hfcoupled.meshing`,
unstructured meshes), like the initial cracks, so that the band drawn on it is resolved along
its whole length and not only where mesh nodes happen to lie near it. It is seeded in one of
two ways (case key ``natural_fractures``):

``seed = "damage"``
    Initial damage d = d_0 P(r), P the optimal profile of the damage functional across a crack
    (AT1: (1 − r/(2ℓ))² for r < 2ℓ; AT2: exp(−r/ℓ)) and r (m) the distance to the polyline;
    where bands overlap (other natural fractures, initial cracks) the largest damage is kept.
    It is the irreversibility bound from t = 0, so the flaw can only grow. d_0 = 1 is an open,
    cohesionless flaw, as the initial cracks are (but without a fully damaged core); d_0 < 1 a
    partly damaged band, its stiffness degraded by (1 − d)² + k_res.

``seed = "weak"``
    An intact band of lower fracture energy: G_c × f (f = ``toughness_factor``) in the cells
    whose midpoint lies within the band half-width 2ℓ of the polyline (:func:`band_half_width`),
    multiplying the Weibull G_c multiplier of heterogeneous rock cell by cell. Where weak bands
    overlap, the smallest factor holds (a point is in a flaw or not). ℓ is *not* changed in the
    band, so by the strength relation of the functional (AT1: σ_c = sqrt(3 G_c E'/(8 ℓ)),
    :mod:`hfcoupled.damage`) the band's tensile strength is sqrt(f) T and its toughness
    K_IC = sqrt(G_c E') is sqrt(f) K_IC: one factor lowers both. There is no separate strength
    factor on purpose: lowering T without G_c needs ℓ ∝ G_c E'/T² to grow in the band, i.e. a
    damage profile wider than the band that is meant to contain it.

The seed papers model natural fractures as weak contacts (PFC smooth joints, weak DEM bonds)
or as a pre-existing fracture in the flow model; the two seeds are their continuum analogues:
a weak band is a cemented joint, a damage seed an open one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from mpi4py import MPI

from dolfinx import fem
from dolfinx import mesh as dmesh

from .config import NATURAL_FRACTURE_SEEDS


@dataclass(frozen=True)
class NaturalFracture:
    """A polyline ``points`` (m) seeded as ``seed``: initial damage ``damage`` = d_0, or G_c
    multiplied by ``toughness_factor`` in a band around it."""

    points: tuple[tuple[float, float], ...]
    seed: str
    damage: float = 1.0
    toughness_factor: float = 1.0

    @property
    def segments(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The straight pieces (start, end) of the polyline (m)."""
        return list(zip(self.points[:-1], self.points[1:]))

    @property
    def length(self) -> float:
        """Length of the polyline (m)."""
        return float(sum(np.hypot(b[0] - a[0], b[1] - a[1]) for a, b in self.segments))


def from_case(case) -> list[NaturalFracture]:
    """The natural fractures of a validated case (:mod:`hfcoupled.config` checked them)."""
    return [NaturalFracture(tuple(tuple(float(x) for x in p) for p in f["points"]), f["seed"],
                            float(f.get("damage", 1.0)), float(f.get("toughness_factor", 1.0)))
            for f in case["natural_fractures"]]


def band_half_width(length_scale: float) -> float:
    """Half-width (m) of a weak band: 2ℓ, the support of the AT1 profile. The AT2 profile
    exp(−r/ℓ) has none; within 2ℓ of its crack lies 1 − e⁻⁴ = 98 % of its dissipation."""
    return 2.0 * length_scale


def distance_to_segments(x: np.ndarray, segments) -> np.ndarray:
    """Distance (m) of the points ``x`` (n × 2, m) to the nearest of the ``segments``."""
    nearest = np.full(x.shape[0], np.inf)
    for start, end in segments:
        a, b = np.asarray(start, float), np.asarray(end, float)
        t = np.clip((x - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        nearest = np.minimum(nearest, np.linalg.norm(x - (a + t[:, None] * (b - a)), axis=1))
    return nearest


def toughness_multiplier(mesh: dmesh.Mesh, fractures: list[NaturalFracture],
                         half_width: float) -> fem.Function | None:
    """The DG0 factor of G_c from the weak bands: ``toughness_factor`` in the cells (owned and
    ghost) whose midpoint is within ``half_width`` (m) of a weak polyline, the smallest where
    bands overlap, 1 elsewhere; None if no fracture is seeded weak. It depends on the cell
    midpoints only, so it is the same on any number of ranks."""
    weak = [f for f in fractures if f.seed == "weak"]
    if not weak:
        return None
    tdim = mesh.topology.dim
    cell_map = mesh.topology.index_map(tdim)
    cells = np.arange(cell_map.size_local + cell_map.num_ghosts, dtype=np.int32)
    midpoints = dmesh.compute_midpoints(mesh, tdim, cells)[:, :2]
    factor = np.ones(cells.size)
    for fracture in weak:
        inside = distance_to_segments(midpoints, fracture.segments) <= half_width
        factor[inside] = np.minimum(factor[inside], fracture.toughness_factor)
    space = fem.functionspace(mesh, ("DG", 0))
    multiplier = fem.Function(space, name="natural_fracture_toughness_factor")
    multiplier.x.array[space.dofmap.list[: cells.size, 0]] = factor
    return multiplier


def summary(fractures: list[NaturalFracture], half_width: float,
            multiplier: fem.Function | None) -> dict:
    """What was seeded, for summary.json: count and total length (m) per seed, the weak band's
    half-width (m) and the area (m²) of its cells."""
    result = {"count": len(fractures),
              "total_length_m": sum((f.length for f in fractures), 0.0)}
    for seed in NATURAL_FRACTURE_SEEDS:
        chosen = [f for f in fractures if f.seed == seed]
        result[seed] = {"count": len(chosen), "length_m": sum((f.length for f in chosen), 0.0)}
    result["damage"]["initial_damage"] = [f.damage for f in fractures if f.seed == "damage"]
    result["weak"]["toughness_factor"] = [f.toughness_factor for f in fractures
                                          if f.seed == "weak"]
    if multiplier is not None:
        result["weak"]["band_half_width_m"] = half_width
        result["weak"]["band_area_m2"] = _weak_area(multiplier)
    return result


def _weak_area(multiplier: fem.Function) -> float:
    """Area (m²) of the cells where the factor is below 1."""
    weak = fem.Function(multiplier.function_space)
    weak.x.array[:] = multiplier.x.array < 1.0
    mesh = multiplier.function_space.mesh
    local = fem.assemble_scalar(fem.form(weak * ufl.dx(domain=mesh)))
    return mesh.comm.allreduce(local, op=MPI.SUM)
