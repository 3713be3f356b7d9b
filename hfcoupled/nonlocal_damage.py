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
nonlocal. δ → 0 is the local model (each cell sees only itself).

Discretisation: ψ⁺ by its cell means (DG0), ψ̄_K = ∫_K ψ⁺ dx / |K|, and the integrals by the
midpoint rule over cells, Ȳ_K = Σ_J ω(|x_K − x_J|/δ) |J| ψ̄_J / Σ_J ω(|x_K − x_J|/δ) |J|, x the
centroids. The matrix of these weights is built once per mesh with a k-d tree
(scipy.spatial.cKDTree) and kept as a scipy CSR matrix: rows the owned cells of a rank, columns
all cells of the mesh, whose centroids, volumes and (at each damage solve) cell means every rank
gathers (MPI Allgatherv). So the average is the same on any number of ranks; the cost is
O(N) memory per rank for the N gathered cells (3 doubles each) plus the rank's share of the
nonzeros, about N (π δ²/|K|) — 400 per cell at δ = 8h — and one Allgatherv of N doubles per
damage solve: fine for the 10⁴–10⁵ cells of our 2D cases, not for 10⁷ (that would need ghost
layers of width δ instead).
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse
import ufl
from mpi4py import MPI
from scipy.spatial import cKDTree

from dolfinx import fem
from dolfinx.fem import petsc as fem_petsc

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
    """The normalised kernel average of a scalar field over the cells of a mesh (DG0)."""

    def __init__(self, mesh, kernel: str, horizon: float):
        if kernel not in KERNELS:
            raise ValueError(f"damage.kernel = {kernel!r}: allowed {', '.join(KERNELS)}")
        if not horizon > 0:
            raise ValueError(f"damage.horizon = {horizon!r} m: must be > 0")
        self.mesh, self.kernel, self.horizon = mesh, kernel, horizon
        self.comm = mesh.comm
        self.space = fem.functionspace(mesh, ("DG", 0))
        self.averaged = fem.Function(self.space, name="averaged_driving_energy")
        tdim = mesh.topology.dim
        owned = mesh.topology.index_map(tdim).size_local
        self.cells = np.arange(owned, dtype=np.int32)
        self.dofs = self.space.dofmap.list[self.cells, 0]
        volume = fem_petsc.assemble_vector(fem.form(ufl.TestFunction(self.space) * ufl.dx))
        self.volumes = volume.array[self.dofs].copy()
        volume.destroy()
        geometry = mesh.geometry
        # vertex coordinates sorted before the mean: a cell's centroid comes out to the last bit
        # whatever the partition's vertex order, so cells on the horizon edge (ρ = 1, where the
        # constant kernel jumps) are in or out alike on any number of ranks
        nodes = geometry.x[geometry.dofmap[self.cells]][:, :, :tdim]
        self.centroids = np.sort(nodes, axis=1).mean(axis=1)
        self.counts = np.array(self.comm.allgather(owned))
        all_centroids = self._gather(self.centroids)
        all_volumes = self._gather(self.volumes)
        pairs = cKDTree(self.centroids).sparse_distance_matrix(
            cKDTree(all_centroids), horizon, output_type="ndarray")
        weights = KERNELS[kernel](pairs["v"] / horizon) * all_volumes[pairs["j"]]
        matrix = scipy.sparse.csr_matrix((weights, (pairs["i"], pairs["j"])),
                                         shape=(owned, len(all_volumes)))
        self.kernel_masses = np.asarray(matrix.sum(axis=1)).ravel()  # Σ_J ω |J|, m²
        self.matrix = scipy.sparse.diags(1.0 / self.kernel_masses) @ matrix
        self.neighbours = np.diff(self.matrix.indptr)  # cells in each owned cell's horizon
        self.source_form = None
        largest = self.comm.allreduce(
            mesh.h(tdim, self.cells).max() if owned else 0.0, op=MPI.MAX)
        if horizon < largest:
            warnings.warn(
                f"damage.horizon = {horizon!r} m is smaller than the largest cell ({largest:.3g} "
                f"m): the horizon holds little more than the cell itself, so the average is the "
                f"local driving force and the kernel hardly matters; use δ ≥ h",
                NonlocalResolutionWarning, stacklevel=2)

    def _gather(self, local: np.ndarray) -> np.ndarray:
        """Owned rows of every rank, in rank order (collective)."""
        local = np.ascontiguousarray(local, dtype=np.float64)
        row = int(np.prod(local.shape[1:]))
        out = np.empty((int(self.counts.sum()),) + local.shape[1:], dtype=np.float64)
        self.comm.Allgatherv(local, [out, self.counts * row, MPI.DOUBLE])
        return out

    def average(self, cell_means: np.ndarray) -> np.ndarray:
        """Ȳ on the owned cells for the cell means ψ̄ on the owned cells (collective)."""
        return self.matrix @ self._gather(cell_means)

    def bind(self, source) -> None:
        """The UFL expression (e.g. ψ⁺, J/m³) that :meth:`update` averages into ``averaged``."""
        self.source_form = fem.form(source * ufl.TestFunction(self.space) * ufl.dx)

    def cell_means(self) -> np.ndarray:
        """ψ̄_K = ∫_K source dx / |K| on the owned cells."""
        integrals = fem_petsc.assemble_vector(self.source_form)
        means = integrals.array[self.dofs] / self.volumes
        integrals.destroy()
        return means

    def update(self) -> None:
        """averaged ← Ȳ of the bound source at its current state (collective)."""
        self.averaged.x.array[self.dofs] = self.average(self.cell_means())
        self.averaged.x.scatter_forward()


class NonlocalDamageField(DamageField):
    """A :class:`~hfcoupled.damage.DamageField` driven by the kernel average Ȳ of ψ⁺."""

    def __init__(self, mesh, kernel: str, horizon: float):
        super().__init__(mesh)
        self.average = NonlocalAverage(mesh, kernel, horizon)

    def setup(self, model, driving_energy, linear_solver: str = "lu",
              prefix: str = "damage_") -> None:
        self.average.bind(driving_energy)
        super().setup(model, self.average.averaged, linear_solver, prefix)

    def solve(self) -> int:
        """Average ψ⁺ of the current displacement, then minimise in d as the local field does."""
        self.average.update()
        return super().solve()
