"""Bulk meshes: a rectangle of triangles with its four sides tagged.

gmsh makes the (unstructured, Frontal-Delaunay) triangulation on rank 0; dolfinx distributes it
with ghosting of shared facets, which the interior-facet integrals of the fracture model need.

Local refinement: a fracture needs h of a fraction of the damage length ℓ where it runs, the
rest of the rock does not. A :class:`Refinement` is a segment with a size ``mesh_size`` within
``width`` of it; beyond, the size grows linearly (by :data:`GRADING` per unit distance) to the
domain's ``mesh_size`` (gmsh Distance + Threshold fields).

Embedded segments (the initial cracks) are edges of the mesh, so that a damage band drawn on
them is fully damaged (d = 1) along its whole length, not only at the nodes that happen to lie
near it.
"""

from __future__ import annotations

from dataclasses import dataclass

import gmsh
import numpy as np
from mpi4py import MPI

from dolfinx import mesh as dmesh
from dolfinx.io import gmsh as dgmsh

SIDE_TAGS = {"left": 1, "right": 2, "bottom": 3, "top": 4}

#: growth of the mesh size with the distance from a refined band (m per m): 0.2 makes
#: neighbouring triangles differ by about 20 %
GRADING = 0.2


@dataclass(frozen=True)
class Refinement:
    """Mesh size ``mesh_size`` (m) within ``width`` (m) of the segment ``start``–``end`` (m)."""

    start: tuple[float, float]
    end: tuple[float, float]
    mesh_size: float
    width: float


@dataclass
class Domain:
    """A distributed mesh with its facet tags (:data:`SIDE_TAGS`) and size (m)."""

    mesh: dmesh.Mesh
    facet_tags: dmesh.MeshTags
    width: float
    height: float

    def outward_normal(self, side: str) -> np.ndarray:
        return {"left": np.array([-1.0, 0.0]), "right": np.array([1.0, 0.0]),
                "bottom": np.array([0.0, -1.0]), "top": np.array([0.0, 1.0])}[side]


def rectangle(comm: MPI.Comm, width: float, height: float, mesh_size: float,
              structured: bool = False, refinements: tuple[Refinement, ...] = (),
              embedded: tuple = ()) -> Domain:
    """Triangulate [0, width] x [0, height] (m) with triangles of size about ``mesh_size`` (m),
    finer in the ``refinements``, with the segments ``embedded`` ((start, end) pairs, m) as
    mesh edges (unstructured meshes only)."""
    partitioner = dmesh.create_cell_partitioner(dmesh.GhostMode.shared_facet, 2)
    if structured and (refinements or embedded):
        raise ValueError("local refinement and embedded segments need an unstructured mesh")
    if structured:
        nx = max(1, round(width / mesh_size))
        ny = max(1, round(height / mesh_size))
        msh = dmesh.create_rectangle(comm, [np.zeros(2), np.array([width, height])], [nx, ny],
                                     dmesh.CellType.triangle, partitioner=partitioner,
                                     diagonal=dmesh.DiagonalType.right)
    else:
        msh = _gmsh_rectangle(comm, width, height, mesh_size, partitioner, refinements,
                              embedded)
    return Domain(msh, _tag_sides(msh, width, height), width, height)


def _gmsh_rectangle(comm, width, height, mesh_size, partitioner, refinements,
                    embedded) -> dmesh.Mesh:
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("rectangle")
        if comm.rank == 0:
            surface = gmsh.model.occ.addRectangle(0.0, 0.0, 0.0, width, height)
            lines = [gmsh.model.occ.addLine(gmsh.model.occ.addPoint(*a, 0.0),
                                            gmsh.model.occ.addPoint(*b, 0.0))
                     for a, b in embedded]
            if lines:  # the surface cut by the segments: they become edges of its mesh
                pieces, _ = gmsh.model.occ.fragment([(2, surface)], [(1, l) for l in lines])
                surfaces = [tag for dim, tag in pieces if dim == 2]  # > 1 if a segment cuts it
            else:
                surfaces = [surface]
            gmsh.model.occ.synchronize()
            gmsh.model.addPhysicalGroup(2, surfaces, tag=1)
            if refinements:
                _size_fields(refinements, mesh_size)
            else:
                gmsh.option.setNumber("Mesh.MeshSizeMin", mesh_size)
                gmsh.option.setNumber("Mesh.MeshSizeMax", mesh_size)
            gmsh.option.setNumber("Mesh.Algorithm", 6)
            gmsh.model.mesh.generate(2)
        data = dgmsh.model_to_mesh(gmsh.model, comm, 0, gdim=2, partitioner=partitioner)
    finally:
        gmsh.finalize()
    return data.mesh


def _size_fields(refinements, mesh_size) -> None:
    """The background size: the minimum of one Threshold field per refinement."""
    thresholds = []
    for band in refinements:
        a = gmsh.model.occ.addPoint(*band.start, 0.0)
        b = gmsh.model.occ.addPoint(*band.end, 0.0)
        line = gmsh.model.occ.addLine(a, b)
        gmsh.model.occ.synchronize()
        distance = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(distance, "CurvesList", [line])
        # sample the segment at a tenth of the fine size, so the distance is exact enough
        length = float(np.hypot(band.end[0] - band.start[0], band.end[1] - band.start[1]))
        gmsh.model.mesh.field.setNumber(distance, "Sampling",
                                        max(2, int(np.ceil(10 * length / band.mesh_size))))
        threshold = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(threshold, "InField", distance)
        gmsh.model.mesh.field.setNumber(threshold, "SizeMin", band.mesh_size)
        gmsh.model.mesh.field.setNumber(threshold, "SizeMax", mesh_size)
        gmsh.model.mesh.field.setNumber(threshold, "DistMin", band.width)
        gmsh.model.mesh.field.setNumber(
            threshold, "DistMax", band.width + (mesh_size - band.mesh_size) / GRADING)
        thresholds.append(threshold)
    minimum = gmsh.model.mesh.field.add("Min")
    gmsh.model.mesh.field.setNumbers(minimum, "FieldsList", thresholds)
    gmsh.model.mesh.field.setAsBackgroundMesh(minimum)
    for option in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints",
                   "Mesh.MeshSizeFromCurvature"):
        gmsh.option.setNumber(option, 0)


def _tag_sides(msh: dmesh.Mesh, width: float, height: float) -> dmesh.MeshTags:
    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim - 1, tdim)
    tol = 1e-9 * max(width, height)
    where = {"left": lambda x: np.isclose(x[0], 0.0, atol=tol),
             "right": lambda x: np.isclose(x[0], width, atol=tol),
             "bottom": lambda x: np.isclose(x[1], 0.0, atol=tol),
             "top": lambda x: np.isclose(x[1], height, atol=tol)}
    facets, values = [], []
    for side, marker in where.items():
        found = dmesh.locate_entities_boundary(msh, tdim - 1, marker)
        facets.append(found)
        values.append(np.full(found.size, SIDE_TAGS[side], dtype=np.int32))
    facets = np.concatenate(facets)
    values = np.concatenate(values)
    order = np.argsort(facets)
    return dmesh.meshtags(msh, tdim - 1, facets[order], values[order])
