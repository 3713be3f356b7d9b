"""Nonlocal damage (hfcoupled.nonlocal_damage): the kernel average and runs with it.

The average alone on small meshes (uniform and linear fields, kernel masses), then coarse runs:
a bar in uniform tension (averaging a uniform ψ⁺ changes nothing, so the AT1 strength holds),
a small plate with an initial crack (δ below the cell spacing is the local model; 1 vs 2 ranks).
"""

import numpy as np
import pytest
import ufl
from mpi4py import MPI

import hfcoupled
from dolfinx import fem, mesh as dmesh
from hfcoupled import config, damage, meshing
from hfcoupled import nonlocal_damage as nl

KERNELS = list(nl.KERNELS)
COMM = MPI.COMM_WORLD


def lattice(n: int):
    """The unit square in n × n squares. With the one-point rule (degree 1) the points are the
    centres, a lattice point-symmetric about each of its points, so a symmetric kernel
    reproduces linear fields exactly inside (a triangle mesh's points have no such symmetry)."""
    return dmesh.create_rectangle(COMM, [[0.0, 0.0], [1.0, 1.0]], [n, n],
                                  dmesh.CellType.quadrilateral)


@pytest.mark.parametrize("kernel", KERNELS)
def test_uniform_field_is_unchanged_also_at_the_boundary(kernel):
    mesh = meshing.rectangle(COMM, 1.0, 0.5, 0.05).mesh  # gmsh, unstructured
    average = nl.NonlocalAverage(mesh, kernel, 0.12)
    average.bind(fem.Constant(mesh, 7.5e3))
    average.update()
    values = average.averaged.x.array[average.dofs]
    assert COMM.allreduce(np.abs(values - 7.5e3).max(), op=MPI.MAX) < 1e-12 * 7.5e3


@pytest.mark.parametrize("kernel", KERNELS)
def test_linear_field_is_unchanged_away_from_the_boundary(kernel):
    # δ = 0.21 is no lattice distance (21/4 cells), so no cell sits exactly on the horizon
    # edge, where rounding would decide for the constant kernel.
    delta = 0.21
    mesh = lattice(20)
    x = ufl.SpatialCoordinate(mesh)
    average = nl.NonlocalAverage(mesh, kernel, delta, degree=1)
    average.bind(2.0 + 3.0 * x[0] + 4.0 * x[1])
    values = average.values()
    change = average.average(values) - values
    point = average.points
    inside = np.all((point > delta) & (point < 1 - delta), axis=1)
    corner = np.all(point < 0.05, axis=1)
    scale = 5.0 * delta  # |∇f| δ
    inner_error = np.abs(change[inside]).max(initial=0.0)
    assert COMM.allreduce(inner_error, op=MPI.MAX) < 1e-12 * scale  # round-off only
    # At the corner the horizon is a quarter disc whose weighted centre lies 0.28 δ (cubic) to
    # 0.42 δ (constant) inside along each axis: the average is biased upwards there by about
    # 7 × 0.28–0.42 δ, at least 0.4 |∇f| δ (the price of normalising over the inside part).
    corner_bias = change[corner].min(initial=np.inf)
    assert COMM.allreduce(corner_bias, op=MPI.MIN) > 0.2 * scale


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_mass_is_the_lattice_sum_and_tends_to_the_integral(kernel):
    n, delta = 40, 0.2625  # δ = 10.5 cells, again no lattice distance
    average = nl.NonlocalAverage(lattice(n), kernel, delta, degree=1)
    h = 1.0 / n
    k = np.arange(-11, 12)
    rho = h * np.hypot(*np.meshgrid(k, k)) / delta
    expected = np.sum(np.where(rho <= 1, nl.KERNELS[kernel](rho), 0.0)) * h**2  # by hand
    inside = np.all((average.points > delta) & (average.points < 1 - delta), axis=1)
    masses = average.kernel_masses[inside]
    assert COMM.allreduce(np.abs(masses - expected).max(initial=0.0), op=MPI.MAX) < (
        1e-12 * expected)
    # The continuum mass 2π δ² ∫ω ρ dρ is met up to the lattice (midpoint-rule) error. For the
    # continuous kernels that is O((h/δ)²) ≈ 0.9% here (measured 0.07% conical, 0.002%
    # cubic); for the constant one the cells cut by the horizon edge count whole or not at all,
    # bounded by Gauss's |N − πR²| ≤ π(√2 R + 1/2) at R = 10.5 cells: 14% (measured 0.8%).
    tolerance = 0.14 if kernel == "constant" else 0.009
    assert expected == pytest.approx(nl.kernel_mass(kernel, delta), rel=tolerance)


def test_tiny_horizon_returns_the_field_where_the_form_integrates_it():
    """Each point alone in its horizon: Ȳ = the field, value for value at the points of the
    measure the damage form uses (catches a mismatch of point order and dof order)."""
    mesh = meshing.rectangle(COMM, 1.0, 1.0, 0.1).mesh
    x = ufl.SpatialCoordinate(mesh)
    with pytest.warns(nl.NonlocalResolutionWarning):
        average = nl.NonlocalAverage(mesh, "conical", 1e-6)
    field = x[0] ** 2 + 3.0 * x[1]
    average.bind(field)
    average.update()
    assert COMM.allreduce(average.neighbours.max(), op=MPI.MAX) == 1
    mismatch = fem.assemble_scalar(fem.form((average.averaged - field) ** 2 * average.measure))
    assert COMM.allreduce(mismatch, op=MPI.SUM) < 1e-24


def test_horizon_below_the_cell_size_is_warned_about():
    mesh = meshing.rectangle(COMM, 1.0, 1.0, 0.1, structured=True).mesh
    with pytest.warns(nl.NonlocalResolutionWarning, match="damage.horizon = 0.05 m"):
        nl.NonlocalAverage(mesh, "conical", 0.05)


# --------------------------------------------------------------------------- runs
T, E, NU, GC = 5.0e6, 1.0e10, 0.2, 100.0  # Pa, Pa, -, J/m²


def test_bar_in_uniform_tension_peaks_at_the_strength():
    """As tests/test_damage.py's AT1 bar (0.2 m × 0.02 m, h = 4 mm, ℓ = 15.6 mm from T): before
    localisation ψ⁺ is uniform, which the normalised average leaves as it is."""
    width, height = 0.2, 0.02
    u_c = width * T / damage.plane_strain_modulus(E, NU)
    rate = 1.3e-4  # lands no step on u_c: the peak is the last elastic step, within 1.2%
    end = 1.2 * u_c / rate
    result = hfcoupled.run(config.from_dict({
        "domain": {"width": width, "height": height, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "nonlocal", "kernel": "cubic"},
        "time": {"end": end, "dt": end / 100},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "right": {"mechanical": "displacement", "displacement_rate": rate}}}),
        quiet=True)
    summary = result.summary["damage"]
    assert summary["kernel"] == "cubic"
    assert summary["horizon_m"] == summary["length_scale_m"]  # the default δ = ℓ
    assert summary["peak_force_right_N_per_m"] / height == pytest.approx(T, rel=0.02)
    assert summary["damage_max"] > 0.99


ELL = 0.01  # m


def cracked_plate(comm, model="local", kernel="conical", horizon=None):
    """Quarter of a plate 12ℓ × 12ℓ with a centre crack of length 5ℓ, pulled at its top:
    6ℓ × 6ℓ, h = ℓ/2 (288 cells), symmetry rollers on the left and bottom, the crack along the
    bottom edge. Non-uniform ψ⁺ (the crack tip), so the average changes the driving force."""
    table = {
        "domain": {"width": 6 * ELL, "height": 6 * ELL, "mesh_size": ELL / 2, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": model, "length_scale": ELL,
                   "initial_cracks": [{"start": [0.0, 0.0], "end": [2.5 * ELL, 0.0]}]},
        "time": {"end": 3e-5, "dt": 3e-5 / 30},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "top": {"mechanical": "displacement", "displacement_rate": 1.0}}}
    if model == "nonlocal":
        table["damage"].update(kernel=kernel, horizon=horizon)
    return hfcoupled.run(config.from_dict(table), quiet=True, comm=comm)


def test_horizon_below_the_cell_spacing_is_the_local_model():
    """δ = 0.1ℓ is below the distance between neighbouring points (h/(2√2) = 0.18ℓ for the
    3-point rule): each point averages only itself, so the damage sees ψ⁺ as the local model
    does, only integrated with the 3-point rule instead of the local form's own (degree 4,
    6 points). That quadrature difference, on a driving force that varies on the scale ℓ at
    h = ℓ/2, is what the 2% allows (measured +1.3% on the peak force)."""
    local = cracked_plate(COMM)
    with pytest.warns(nl.NonlocalResolutionWarning):
        small = cracked_plate(COMM, "nonlocal", "conical", 0.1 * ELL)
    forces = [np.abs(r.timeseries.column("force_top")) for r in (local, small)]
    assert forces[1].max() == pytest.approx(forces[0].max(), rel=0.02)


def test_cracked_plate_is_the_same_on_one_and_two_ranks():
    if COMM.size < 2:
        pytest.skip("compares a parallel run with a serial one: run under mpiexec -n 2")
    # constant kernel and δ = 2h: cells lie exactly on the horizon edge, where only
    # partition-independent centroids keep the same neighbours on any number of ranks
    forces = [cracked_plate(comm, "nonlocal", "constant", ELL).timeseries.column("force_top")
              for comm in (COMM, MPI.COMM_SELF)]
    assert np.allclose(forces[0], forces[1], rtol=1e-6, atol=1e-6 * np.abs(forces[1]).max())
