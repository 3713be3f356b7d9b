"""Nonlocal damage: the driving energy averaged over a horizon with a peridynamic kernel.

The continuum form of the influence function w(r) of state-based peridynamics (the seed
poster's influence-function study): with u fixed, as in each damage solve of the staggered
loop, the damage problem is driven by the kernel average of ψ⁺ instead of ψ⁺ itself::

    Ȳ(x) = ∫_Ω ω(|x − y|/δ) ψ⁺(y) dy / ∫_Ω ω(|x − y|/δ) dy,

δ the horizon (m), ω(ρ) = 0 for ρ > 1 and, for ρ ≤ 1,

- ``constant``: ω = 1 (every point of the horizon counts alike);
- ``conical``:  ω = 1 − ρ (linear decay, continuous at the horizon);
- ``cubic``:    ω = 1 − 3ρ² + 2ρ³ (smooth: zero slope at the centre and at the horizon).

The normalisation keeps a uniform field unchanged, also next to a boundary, where only the part
of the horizon inside Ω counts; a linear field is unchanged away from boundaries (the kernels are
symmetric). The mechanics keeps the local g(d) ψ⁺, so only where damage starts and grows is
nonlocal. δ → 0 is the local model (each point sees only itself).

Discretisation: ψ⁺ by its values at the quadrature points of the damage problem's driving term
(degree 2: three points per triangle), the integrals by that same quadrature rule,
Ȳ_i = Σ_j ω(|x_i − x_j|/δ) w_j ψ⁺_j / Σ_j ω(|x_i − x_j|/δ) w_j, w_j = |det J| × the rule's weight.
So a horizon smaller than the spacing of the points is exactly the local model integrated with
that rule (cell means, DG0, would not be: they move the large ψ⁺ of the crack band's centre onto
the cell's less damaged side, 6–10% on the peak load at h = ℓ/4–ℓ/2 even for δ → 0). The
matrix of these weights is built once per mesh with a k-d tree (scipy.spatial.cKDTree) and kept
as a scipy CSR matrix: rows the points of a rank's owned cells, columns all points of the mesh,
whose coordinates, weights and (at each damage solve) ψ⁺ values every rank gathers (MPI
Allgatherv). So the average is the same on any number of ranks. Cost: O(N) memory per rank for
the N = 3 × cells gathered points, plus the rank's share of the nonzeros, N × (points per
horizon) ≈ N × 6π (δ/h)² (≈ 1200 at δ = 8h: 170 MB for 4,000 cells at δ = 8h, so keep δ/h
modest), and one Allgatherv of N doubles per damage solve; fine for the 10³–10⁵ cells of our 2D
cases at δ ≲ 4h, not beyond (that would need ghost layers of width δ instead of the gather).
"""

from __future__ import annotations

import warnings

import basix
import basix.ufl
import numpy as np
import scipy.sparse
import ufl
from mpi4py import MPI
from scipy.spatial import cKDTree

from dolfinx import fem

from .damage import DamageField

KERNELS = {
    "constant": lambda rho: np.ones_like(rho),
    "conical": lambda rho: 1.0 - rho,
    "cubic": lambda rho: 1.0 - 3.0 * rho**2 + 2.0 * rho**3,
}
# ∫_0^1 ω(ρ) ρ dρ: the kernel's mass over a full 2D horizon is 2π δ² times this
RADIAL_MOMENTS = {"constant": 1.0 / 2.0, "conical": 1.0 / 6.0, "cubic": 3.0 / 20.0}


def kernel_mass(kernel: str, horizon: float) -> float:
    """∫_{|z| < δ} ω(|z|/δ) dz (m²): the denominator of Ȳ for a horizon wholly inside Ω."""
    return 2.0 * np.pi * horizon**2 * RADIAL_MOMENTS[kernel]


class NonlocalResolutionWarning(UserWarning):
    """The horizon is smaller than the mesh: the average degenerates to the local field."""


class NonlocalAverage:
    """The normalised kernel average of a scalar field over the quadrature points of a mesh.

    ``degree``: of the quadrature rule (basix's default scheme for it); the averaged field
    ``averaged`` lives in the matching quadrature space and must be integrated with ``measure``.
    """

    def __init__(self, mesh, kernel: str, horizon: float, degree: int = 2):
        if kernel not in KERNELS:
            raise ValueError(f"damage.kernel = {kernel!r}: allowed {', '.join(KERNELS)}")
        if not horizon > 0:
            raise ValueError(f"damage.horizon = {horizon!r} m: must be > 0")
        self.mesh, self.kernel, self.horizon = mesh, kernel, horizon
        self.comm = mesh.comm
        cell = mesh.basix_cell()
        self.reference_points, reference_weights = basix.make_quadrature(cell, degree)
        self.space = fem.functionspace(mesh, basix.ufl.quadrature_element(
            cell, value_shape=(), points=self.reference_points, weights=reference_weights))
        self.measure = ufl.dx(metadata={"quadrature_degree": degree})
        self.averaged = fem.Function(self.space, name="averaged_driving_energy")
        tdim = mesh.topology.dim
        owned = mesh.topology.index_map(tdim).size_local
        self.cells = np.arange(owned, dtype=np.int32)
        self.dofs = self.space.dofmap.list[self.cells].ravel()  # point order: cell by cell
        self.points = self._evaluate(ufl.SpatialCoordinate(mesh)).reshape(-1, tdim)
        jacobian = np.abs(self._evaluate(ufl.JacobianDeterminant(mesh)))
        self.weights = (jacobian.reshape(owned, -1) * reference_weights).ravel()  # m²
        self.counts = np.array(self.comm.allgather(len(self.weights)))
        all_points = self._gather(self.points)
        all_weights = self._gather(self.weights)
        pairs = cKDTree(self.points).sparse_distance_matrix(
            cKDTree(all_points), horizon, output_type="ndarray")
        influence = KERNELS[kernel](pairs["v"] / horizon) * all_weights[pairs["j"]]
        matrix = scipy.sparse.csr_matrix((influence, (pairs["i"], pairs["j"])),
                                         shape=(len(self.weights), len(all_weights)))
        self.kernel_masses = np.asarray(matrix.sum(axis=1)).ravel()  # Σ_j ω w_j, m²
        self.matrix = scipy.sparse.diags(1.0 / self.kernel_masses) @ matrix
        self.neighbours = np.diff(self.matrix.indptr)  # points in each owned point's horizon
        self.source = None
        largest = self.comm.allreduce(
            mesh.h(tdim, self.cells).max() if owned else 0.0, op=MPI.MAX)
        if horizon < largest:
            warnings.warn(
                f"damage.horizon = {horizon!r} m is smaller than the largest cell ({largest:.3g} "
                f"m): the horizon holds little more than the cell itself, so the average is "
                f"nearly the local driving force and the kernel hardly matters; use δ ≥ h",
                NonlocalResolutionWarning, stacklevel=2)

    def _evaluate(self, expression) -> np.ndarray:
        """An expression at the quadrature points of the owned cells, (cells, points, …)."""
        return fem.Expression(expression, self.reference_points).eval(self.mesh, self.cells)

    def _gather(self, local: np.ndarray) -> np.ndarray:
        """Rows of every rank, in rank order (collective)."""
        local = np.ascontiguousarray(local, dtype=np.float64)
        row = int(np.prod(local.shape[1:]))
        out = np.empty((int(self.counts.sum()),) + local.shape[1:], dtype=np.float64)
        self.comm.Allgatherv(local, [out, self.counts * row, MPI.DOUBLE])
        return out

    def average(self, values: np.ndarray) -> np.ndarray:
        """Ȳ at the owned points for the values at the owned points (collective)."""
        return self.matrix @ self._gather(values)

    def bind(self, source) -> None:
        """The UFL expression (e.g. ψ⁺, J/m³) that :meth:`update` averages into ``averaged``."""
        self.source = fem.Expression(source, self.reference_points)

    def values(self) -> np.ndarray:
        """The bound source at the owned points, cell by cell."""
        return self.source.eval(self.mesh, self.cells).ravel()

    def update(self) -> None:
        """averaged ← Ȳ of the bound source at its current state (collective)."""
        self.averaged.x.array[self.dofs] = self.average(self.values())
        self.averaged.x.scatter_forward()


class NonlocalDamageField(DamageField):
    """A :class:`~hfcoupled.damage.DamageField` driven by the kernel average Ȳ of ψ⁺."""

    def __init__(self, mesh, kernel: str, horizon: float):
        super().__init__(mesh)
        self.average = NonlocalAverage(mesh, kernel, horizon)

    def setup(self, model, driving_energy, linear_solver: str = "lu",
              prefix: str = "damage_", load_energy=None) -> None:
        self.average.bind(driving_energy)
        super().setup(model, self.average.averaged, linear_solver, prefix,
                      load_energy=load_energy, driving_measure=self.average.measure)

    def solve(self) -> int:
        """Average ψ⁺ of the current displacement, then minimise in d as the local field does."""
        self.average.update()
        return super().solve()
