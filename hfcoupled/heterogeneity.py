"""Heterogeneous rock: Weibull-distributed multipliers of the nominal rock properties.

Rock is not uniform. Following the usual practice in the modelling of rock fracture
(the "heterogeneity" of RFPA-type and phase-field models), a property P — the fracture energy
G_c (J/m²), the tensile strength T (Pa) or Young's modulus E (Pa) — is taken as

    P(x) = P_0 · λ(x),

with P_0 the nominal value of the case file and λ a dimensionless random *multiplier* with the
Weibull law of shape (homogeneity index) m:

    λ = λ_0 (−ln U)^{1/m},     U uniform on (0, 1],
    P(λ ≤ s) = 1 − exp(−(s/λ_0)^m).

Its mean is λ_0 Γ(1 + 1/m). This module takes λ_0 = 1/Γ(1 + 1/m), so that the mean multiplier
is 1 and P_0 stays the mean of the property. The spread is then measured by the coefficient of
variation of the law, the *heterogeneity index*

    h(m) = sqrt(Γ(1 + 2/m) − Γ(1 + 1/m)²) / Γ(1 + 1/m)

(:func:`weibull_index`): m = 2, 3, 5, 15 give h = 0.52, 0.36, 0.23, 0.08. Small m is very
heterogeneous rock, m → ∞ homogeneous rock.

:func:`weibull_multipliers` returns λ as a cell-wise constant (DG0) :class:`dolfinx.fem.Function`,
either independent from cell to cell or as a correlated random field with a correlation length
ℓ_c (m). Either way the field is fixed by an integer seed and **does not depend on the number of
MPI ranks or on the partition** of the mesh: every rank computes the values of its cells (owned
and ghost) from partition-independent data only.

Cell-wise fields (``correlation_length = 0``)
    The uniform number U of a cell is drawn from numpy's default generator (PCG64) keyed by the
    cell's ``mesh.topology.original_cell_index``: the position of the cell in the cell array
    given to mesh creation, before dolfinx partitions and reorders the cells. For the meshes of
    :mod:`hfcoupled.meshing` that index is a property of the mesh, not of the partition:
    ``dolfinx.mesh.create_rectangle`` numbers its cells in a fixed lexicographic order, and
    ``dolfinx.io.gmsh.model_to_mesh`` reads every cell on one rank in gmsh's element order (gmsh
    meshes the rectangle on rank 0 alone, identically whatever the number of ranks). The global
    index range is cut into blocks of :data:`BLOCK` cells; block k is drawn from
    ``np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0, k)))``, so each rank only
    generates the blocks its cells fall in, and memory stays bounded on large meshes.

Correlated fields (``correlation_length = ℓ_c > 0``)
    A stationary Gaussian random field Z with zero mean, unit variance and the squared-
    exponential (Gaussian) covariance

        C(r) = exp(−r²/ℓ_c²)        (so C(ℓ_c) = e⁻¹ ≈ 0.37, C(2ℓ_c) ≈ 0.02)

    is sampled on a regular grid that covers the bounding box of the whole mesh, with spacing
    ℓ_c/4, by circulant embedding (Dietrich & Newsam 1997): the covariance is wrapped on a
    periodic grid padded by 8ℓ_c beyond the box, whose discrete Fourier transform gives the
    eigenvalues of the covariance matrix, and one FFT of complex white noise scaled by their
    square roots gives a field with exactly that covariance at the grid nodes. Every rank
    computes the same grid from the seed (``SeedSequence(seed, spawn_key=(1,))``). The field is
    evaluated at the cell centroids by multilinear interpolation
    (``scipy.interpolate.RegularGridInterpolator``) and divided by the exact standard deviation
    of the interpolated value (interpolation between correlated nodes slightly lowers the
    variance away from the nodes), so that Z is exactly N(0, 1) at every centroid. The Gaussian
    copula then maps Z to the Weibull law, U = 1 − Φ(Z):

        λ = λ_0 (−ln(1 − Φ(Z)))^{1/m},

    so the marginal law is exactly Weibull(m) while neighbouring cells are correlated. The
    field depends on the mesh only through its bounding box: two meshes of the same domain
    (e.g. a coarse and a fine one) see the same underlying random field.

    The mean is 1 over realisations, not in every realisation: the average of one field over
    a domain of area A fluctuates from seed to seed by about h(m) ℓ_c sqrt(π/A) (e.g. ±0.046
    for m = 2, ℓ_c = 0.05 m on a 1 m x 1 m square), against h(m)/sqrt(number of cells) for a
    cell-wise field.

:func:`field_statistics` measures a sampled field against its law (index, Kolmogorov–Smirnov
distance and p-value; for correlated fields with an effective sample size), identically on any
number of ranks; runs report it per field in summary.json.

Using the same seed for two properties gives them the same U in every cell (perfectly
rank-correlated properties, e.g. weak cells both soft and brittle); use different seeds for
independent properties.

Example::

    from hfcoupled import heterogeneity
    lam = heterogeneity.weibull_multipliers(domain.mesh, shape=5.0, seed=7,
                                            correlation_length=0.05)
    G_c = 100.0 * lam          # J/m², a UFL expression with mean 100 J/m²
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from mpi4py import MPI
from scipy import fft as sfft
from scipy import special, stats
from scipy.interpolate import RegularGridInterpolator

from dolfinx import fem
from dolfinx import mesh as dmesh

#: cells per block of the cell-wise generator (changing it changes every cell-wise field)
BLOCK = 1 << 16
#: grid spacing of the correlated field, as a fraction of the correlation length
GRID_SPACING = 0.25
#: periodic padding of the correlated field's grid beyond the mesh, in correlation lengths;
#: the embedded covariance then differs from C(r) by less than exp(−16) ≈ 1e-7
PADDING = 8.0
#: largest grid (number of points) of a correlated field
MAX_GRID_POINTS = 4_000_000

_CELLWISE, _CORRELATED = 0, 1  # SeedSequence spawn keys of the two kinds of field


def _message(name: str, value, unit: str, what: str) -> str:
    unit = f" {unit}" if unit else ""
    return f"{name} = {value!r}{unit} is not allowed: {what}"


def _check_shape(shape) -> float:
    if (isinstance(shape, bool) or not isinstance(shape, numbers.Real)
            or not math.isfinite(shape) or shape <= 0):
        raise ValueError(_message("heterogeneity.weibull_shape", shape, "",
                                  "must be a finite number > 0 (the Weibull modulus m, "
                                  "typically 1-50; larger is more homogeneous)"))
    return float(shape)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(_message("heterogeneity.seed", seed, "", "must be an integer >= 0"))
    return int(seed)


def _check_correlation_length(length) -> float:
    if (isinstance(length, bool) or not isinstance(length, numbers.Real)
            or not math.isfinite(length) or length < 0):
        raise ValueError(_message("heterogeneity.correlation_length", length, "m",
                                  "must be a finite number >= 0 (0: independent cells)"))
    return float(length)


def weibull_index(shape: float) -> float:
    """The heterogeneity index h(m): the coefficient of variation of the Weibull law of shape m.

    h = sqrt(Γ(1 + 2/m) − Γ(1 + 1/m)²) / Γ(1 + 1/m), independent of the scale λ_0; m = 2, 3, 5,
    15 give 0.523, 0.363, 0.229, 0.0818. It is evaluated as sqrt(expm1(ln Γ(1 + 2/m) −
    2 ln Γ(1 + 1/m))), the same formula written so that it does not overflow for small m
    (Γ(1 + 2/m) alone exceeds the floating-point range below m ≈ 0.012). For large m the
    relative accuracy is about 1e-16 m² (1e-10 at m = 1000), immaterial for rock (m ≲ 100).
    """
    m = _check_shape(shape)
    log_ratio = special.gammaln(1.0 + 2.0 / m) - 2.0 * special.gammaln(1.0 + 1.0 / m)
    return float(np.sqrt(np.expm1(log_ratio)))


def _weibull_scale(m: float) -> float:
    """λ_0 = 1/Γ(1 + 1/m): the scale that makes the mean of the Weibull(m) law 1."""
    return float(np.exp(-special.gammaln(1.0 + 1.0 / m)))


def _multipliers_from_exponential(e: np.ndarray, m: float) -> np.ndarray:
    """λ = λ_0 e^{1/m} for e = −ln U ≥ 0 (a standard exponential number)."""
    with np.errstate(divide="ignore"):  # e = 0 (probability 2^-53) gives λ = 0
        return np.exp(np.log(_weibull_scale(m)) + np.log(e) / m)


def weibull_multipliers(mesh: dmesh.Mesh, shape: float, seed: int,
                        correlation_length: float = 0.0) -> fem.Function:
    """Cell-wise (DG0) field of multipliers with a Weibull(m) marginal normalised to mean 1.

    The scale is λ_0 = 1/Γ(1 + 1/m), so that ``property = nominal * multiplier`` keeps the
    nominal value as the mean, and the coefficient of variation is :func:`weibull_index` (m).

    Args:
        mesh: the (distributed) mesh; one value per cell, owned and ghost cells alike.
        shape: the Weibull modulus m > 0 (dimensionless; case key heterogeneity.weibull_shape).
        seed: an integer >= 0; the same seed gives the same field on any number of ranks.
        correlation_length: ℓ_c (m). 0: independent values per cell (keyed by
            ``mesh.topology.original_cell_index``). > 0: a stationary Gaussian random field with
            covariance exp(−r²/ℓ_c²), sampled by FFT on a grid of spacing ℓ_c/4 over the
            mesh's bounding box, evaluated at the cell centroids and mapped pointwise to the
            Weibull law through the normal CDF (Gaussian copula), so that the marginal is
            exactly Weibull(m). The grid has about (4 L_x/ℓ_c + 33)(4 L_y/ℓ_c + 33) points for a
            domain of L_x × L_y; more than :data:`MAX_GRID_POINTS` is refused.

    Returns:
        A DG0 function named ``weibull_multiplier``, with positive values of mean 1.

    Raises:
        ValueError: invalid shape, seed or correlation length, or a correlation length too
            small for the domain; the message names the key, the value and what is allowed.

    The module docstring explains why the field is independent of the partition. Caveat: for
    cell-wise fields the key ``original_cell_index`` is only partition-independent for meshes
    created from one cell array, like those of :mod:`hfcoupled.meshing`; a mesh refined by
    ``dolfinx.mesh.refine`` on several ranks numbers its cells per rank. Correlated fields
    depend only on the cell centroids and have no such restriction.
    """
    m = _check_shape(shape)
    seed = _check_seed(seed)
    length = _check_correlation_length(correlation_length)

    tdim = mesh.topology.dim
    cell_map = mesh.topology.index_map(tdim)
    num_cells = cell_map.size_local + cell_map.num_ghosts
    if length == 0.0:
        keys = np.asarray(mesh.topology.original_cell_index, dtype=np.int64)[:num_cells]
        exponential = -np.log1p(-_cellwise_uniforms(keys, seed))  # −ln U, U = 1 − r ∈ (0, 1]
    else:
        cells = np.arange(num_cells, dtype=np.int32)
        centroids = dmesh.compute_midpoints(mesh, tdim, cells)[:, : mesh.geometry.dim]
        z = _gaussian_field_at(centroids, _global_box(mesh), length, seed)
        exponential = -stats.norm.logsf(z)  # −ln U, U = 1 − Φ(z): uniform on (0, 1)

    space = fem.functionspace(mesh, ("DG", 0))
    multiplier = fem.Function(space, name="weibull_multiplier")
    dofs = space.dofmap.list[:num_cells, 0]
    multiplier.x.array[dofs] = _multipliers_from_exponential(exponential, m)
    return multiplier


def weibull_law(shape: float):
    """The Weibull(m) law of the multipliers: ``scipy.stats.weibull_min(m, scale=λ_0)``."""
    m = _check_shape(shape)
    return stats.weibull_min(m, scale=_weibull_scale(m))


def field_statistics(multiplier: fem.Function, shape: float,
                     correlation_length: float = 0.0) -> dict:
    """How well a sampled field of multipliers follows its Weibull(m) law (the same on all ranks).

    The values of the owned cells are gathered (one per cell of the global mesh) and sorted, so
    that every number below is independent of the partition to the last bit.

    Returns a dict:
        ``cells``: number of values n; ``mean``: their mean (1 in law);
        ``index_measured``: their coefficient of variation std/mean (population std);
        ``index_formula``: h(m) of :func:`weibull_index`; ``index_relative_error``:
        index_measured/index_formula − 1;
        ``ks_statistic``: the Kolmogorov–Smirnov distance D = sup |F_n − F| between the
        empirical CDF of the n values and the Weibull(m, λ_0) CDF (``scipy.stats.kstest``);
        ``ks_samples``: the number of independent values N the p-value assumes;
        ``ks_pvalue``: P(D_N ≥ D) under the exact two-sided KS law of N samples
        (``scipy.stats.kstwo``).

    Cell-wise fields (ℓ_c = 0) have independent values: N = n and the p-value is that of the
    textbook KS test. The values of a correlated field are not independent, and the KS law of
    n values would reject a perfectly Weibull field (the empirical CDF of one realisation
    wanders like that of far fewer samples). N is then the effective number of independent
    values of a field with covariance exp(−r²/ℓ_c²) on a domain of area A, N = A/(π ℓ_c²)
    (the variance of the domain average of such a field is σ²π ℓ_c²/A, as for N independent
    values; rounded down, between 1 and n). For the empirical CDF the effective number is
    somewhat larger (the correlation of the indicators 1{λ ≤ s} is weaker than that of the
    field), so this p-value errs on the high side: a small one is still a rejection, a large
    one only says the field is not inconsistent with the law at that sample size.
    benchmarks/heterogeneity_statistics.py measures how often either p-value falls below 0.05
    over many seeds.
    """
    m = _check_shape(shape)
    length = _check_correlation_length(correlation_length)
    space = multiplier.function_space
    mesh = space.mesh
    owned = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    local = multiplier.x.array[space.dofmap.list[owned, 0]]
    gathered = mesh.comm.gather(local, root=0)
    lower, upper = _global_box(mesh)  # min/max are exact: the area is the same on all ranks
    result = None
    if mesh.comm.rank == 0:
        values = np.sort(np.concatenate(gathered))
        n = values.size
        if length == 0.0:
            samples = n
        else:
            area = float(np.prod(upper - lower))
            samples = int(min(n, max(1.0, area / (math.pi * length**2))))
        distance = float(stats.kstest(values, weibull_law(m).cdf).statistic)
        mean = float(values.mean())
        index = float(values.std() / mean)
        formula = weibull_index(m)
        result = {"cells": int(n), "mean": mean, "index_measured": index,
                  "index_formula": formula, "index_relative_error": index / formula - 1.0,
                  "ks_statistic": distance, "ks_samples": samples,
                  "ks_pvalue": float(stats.kstwo.sf(distance, samples))}
    return mesh.comm.bcast(result, root=0)


def _cellwise_uniforms(keys: np.ndarray, seed: int) -> np.ndarray:
    """Uniform numbers on [0, 1) for the cells with these global keys, block by block."""
    values = np.empty(keys.size)
    blocks = keys // BLOCK
    order = np.argsort(blocks, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(blocks[order]) != 0]) if keys.size else []
    ends = np.r_[starts[1:], keys.size] if keys.size else []
    for start, end in zip(starts, ends):
        chosen = order[start:end]
        block = int(blocks[chosen[0]])
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_CELLWISE, block)))
        values[chosen] = rng.random(BLOCK)[keys[chosen] - block * BLOCK]
    return values


def _global_box(mesh: dmesh.Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (m) of the bounding box of the whole mesh, on every rank."""
    x = mesh.geometry.x[:, : mesh.geometry.dim]
    lower = np.full(x.shape[1], np.inf)
    upper = np.full(x.shape[1], -np.inf)
    if x.size:
        lower[:], upper[:] = x.min(axis=0), x.max(axis=0)
    mesh.comm.Allreduce(MPI.IN_PLACE, lower, op=MPI.MIN)
    mesh.comm.Allreduce(MPI.IN_PLACE, upper, op=MPI.MAX)
    return lower, upper


def _gaussian_field_at(points: np.ndarray, box, length: float, seed: int) -> np.ndarray:
    """A stationary N(0, 1) field with covariance exp(−r²/ℓ²) at ``points`` (n, d), in m.

    The same on every rank: the grid depends on the box, ℓ and the seed only.
    """
    lower, upper = box
    extent = upper - lower
    spacing = GRID_SPACING * length
    inner, sizes = _grid_sizes(extent, length)
    total = math.prod(sizes)
    if total > MAX_GRID_POINTS:
        area = " x ".join(f"{e:g}" for e in extent)
        raise ValueError(_message(
            "heterogeneity.correlation_length", length, "m",
            f"a domain of {area} m needs a grid of {total:.3g} points (spacing "
            f"{GRID_SPACING:g} correlation lengths, limit {MAX_GRID_POINTS:.0e}); use a "
            f"correlation length of at least {_smallest_length(extent):.3g} m, or 0 for "
            "independent cells"))

    # circulant embedding: covariance of the node offsets, wrapped to the nearest image
    axes = []
    for n in sizes:
        j = np.arange(n)
        axes.append(np.minimum(j, n - j) * spacing)
    log_cov = sum(np.meshgrid(*[-(a / length) ** 2 for a in axes], indexing="ij", sparse=True))
    eigenvalues = sfft.fftn(np.exp(log_cov)).real
    # for this covariance and padding the negative eigenvalues are round-off (~1e-7 at most)
    eigenvalues = np.clip(eigenvalues, 0.0, None)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_CORRELATED,)))
    noise = rng.standard_normal(sizes) + 1j * rng.standard_normal(sizes)
    grid = sfft.fftn(np.sqrt(eigenvalues / total) * noise).real  # exact covariance at nodes
    grid = grid[tuple(slice(0, k + 1) for k in inner)]
    coordinates = [lower[d] + spacing * np.arange(inner[d] + 1) for d in range(len(inner))]

    points = np.clip(points, [c[0] for c in coordinates], [c[-1] for c in coordinates])
    values = RegularGridInterpolator(coordinates, grid, method="linear")(points)
    # Var of (1−t) Z_0 + t Z_1 with Corr(Z_0, Z_1) = ρ is (1−t)² + t² + 2t(1−t)ρ; the
    # covariance and the multilinear weights both factorise by direction, so the variance of
    # the interpolated value is the product over the directions
    variance = np.ones(points.shape[0])
    rho = math.exp(-((spacing / length) ** 2))
    for d in range(points.shape[1]):
        t = (points[:, d] - lower[d]) / spacing
        t -= np.floor(t)
        variance *= (1 - t) ** 2 + t ** 2 + 2 * t * (1 - t) * rho
    return values / np.sqrt(variance)


def _grid_sizes(extent: np.ndarray, length: float) -> tuple[np.ndarray, list[int]]:
    """Grid of the correlated field: nodes lower + j·spacing, j = 0..n−1 (periodic), of which
    j = 0..inner cover the box; n ≥ inner + 1 + PADDING/GRID_SPACING, rounded up to a fast FFT
    length."""
    inner = np.maximum(np.ceil(extent / (GRID_SPACING * length) - 1e-9).astype(int), 1)
    pad = math.ceil(PADDING / GRID_SPACING)
    return inner, [sfft.next_fast_len(int(k) + 1 + pad) for k in inner]


def _smallest_length(extent: np.ndarray) -> float:
    """The smallest correlation length (m, to 3 digits, rounded up) with a grid of at most
    MAX_GRID_POINTS points."""
    def fits(length):
        return math.prod(_grid_sizes(extent, length)[1]) <= MAX_GRID_POINTS

    low, high = 0.0, float(max(extent.max(), 1e-300))
    while not fits(high):
        high *= 2.0
    for _ in range(80):
        mid = 0.5 * (low + high)
        low, high = (low, mid) if fits(mid) else (mid, high)
    unit = 10.0 ** (math.floor(math.log10(high)) - 2)  # one in the third significant digit
    rounded = math.ceil(high / unit) * unit
    while not fits(rounded):  # next_fast_len makes the grid size not quite monotonic in ℓ
        rounded += unit
    return rounded
