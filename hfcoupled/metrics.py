"""Quantities measured on the solution: point values, line profiles and norms (SI units)."""

from __future__ import annotations

import numpy as np
import ufl
from mpi4py import MPI

from dolfinx import fem, geometry


class PointSampler:
    """Evaluates functions of one mesh at fixed points, identically on every rank.

    Each point is evaluated in an owned cell containing it; values found on several ranks
    (points on partition boundaries) are averaged, so the result does not depend on the
    partition beyond round-off. A point outside the mesh is an error, or with
    ``outside=True`` reads NaN. ``tree``: the mesh's bounding-box tree of its cells, if one is
    at hand (it is built otherwise).
    """

    def __init__(self, mesh, points: np.ndarray, outside: bool = False, tree=None):
        points = np.asarray(points, dtype=np.float64)
        self.points = np.zeros((points.shape[0], 3))
        self.points[:, : points.shape[1]] = points
        self.comm = mesh.comm
        tdim = mesh.topology.dim
        owned_cells = mesh.topology.index_map(tdim).size_local
        if tree is None:
            tree = geometry.bb_tree(mesh, tdim, padding=1e-10)
        candidates = geometry.compute_collisions_points(tree, self.points)
        colliding = geometry.compute_colliding_cells(mesh, candidates, self.points)
        self._local, self._cells = [], []
        for i in range(self.points.shape[0]):
            cells = [c for c in colliding.links(i) if c < owned_cells]
            if cells:
                self._local.append(i)
                self._cells.append(cells[0])
        self._local = np.array(self._local, dtype=np.int64)
        self._cells = np.array(self._cells, dtype=np.int32)
        found = np.zeros(self.points.shape[0])
        found[self._local] = 1.0
        self._count = self.comm.allreduce(found, op=MPI.SUM)
        if np.any(self._count == 0) and not outside:
            missing = self.points[self._count == 0][0, :2]
            raise ValueError(f"point ({missing[0]:g}, {missing[1]:g}) m lies outside the mesh")

    def __call__(self, function: fem.Function) -> np.ndarray:
        """Values at the points: shape (n_points,) for scalars, (n_points, dim) for vectors."""
        size = function.function_space.value_size
        values = np.zeros((self.points.shape[0], size))
        if self._local.size:
            values[self._local] = function.eval(self.points[self._local], self._cells).reshape(
                -1, size)
        values = self.comm.allreduce(values, op=MPI.SUM)
        with np.errstate(invalid="ignore"):
            values = values / self._count[:, None]  # 0/0: NaN outside the mesh
        return values[:, 0] if size == 1 else values


def line_points(start, end, count: int) -> np.ndarray:
    """``count`` equally spaced points from ``start`` to ``end`` (m)."""
    s = np.linspace(0.0, 1.0, count)[:, None]
    return (1 - s) * np.asarray(start, float) + s * np.asarray(end, float)


def l2_norm(expression, mesh) -> float:
    """sqrt(∫ expression² dx) over the whole (distributed) mesh."""
    form = fem.form(ufl.inner(expression, expression) * ufl.dx(domain=mesh))
    return float(np.sqrt(mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)))


def interpolate_callable(space, values_at) -> fem.Function:
    """A function of ``space`` interpolating ``values_at(x)`` (x: array (3, n) in m)."""
    function = fem.Function(space)
    function.interpolate(values_at)
    return function


def gather_p1(function):
    """(coordinates (m), values) of a P1 function's owned dofs, gathered on rank 0; (None,
    None) on the other ranks."""
    space = function.function_space
    owned = space.dofmap.index_map.size_local
    xy = space.tabulate_dof_coordinates()[:owned, :2]
    comm = space.mesh.comm
    parts = comm.gather((xy, function.x.array[:owned].copy()), root=0)
    if comm.rank != 0:
        return None, None
    return np.vstack([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
