"""Local mesh refinement, embedded crack segments, traction ramps and the crack pressure.

Exact checks on coarse meshes: the refined band has the requested size; an embedded segment
is a line of mesh nodes, so the drawn crack is fully damaged along it; a plate under a linear
traction ramp follows σ(t) = N_0 + rate · t exactly (dry rock, P2 displacement); and a
pressurised damage band satisfies Clapeyron's theorem, stored energy = ½ p V with
V = −∫ u·∇d dx, which tests that the crack-pressure load is the variation of that potential.
"""

import numpy as np
import pytest
import ufl
from mpi4py import MPI

import hfcoupled
from dolfinx import fem
from hfcoupled import analytical, config, damage, meshing, simulation
from hfcoupled.metrics import PointSampler


def global_max(comm, values):
    return comm.allreduce(values.max() if values.size else -np.inf, op=MPI.MAX)


def test_refined_band_has_the_requested_size(comm):
    band = meshing.Refinement((0.3, 0.5), (0.7, 0.5), mesh_size=0.01, width=0.02)
    domain = meshing.rectangle(comm, 1.0, 1.0, 0.1, refinements=(band,))
    msh = domain.mesh
    cells = np.arange(msh.topology.index_map(2).size_local, dtype=np.int32)
    size = msh.h(2, cells)
    mid = meshing.dmesh.compute_midpoints(msh, 2, cells)
    inside = (np.abs(mid[:, 1] - 0.5) < 0.02) & (mid[:, 0] > 0.3) & (mid[:, 0] < 0.7)
    far = np.hypot(mid[:, 0] - 0.5, mid[:, 1] - 0.5) > 0.45 + (0.1 - 0.01) / meshing.GRADING
    # gmsh meets a target size within tens of per cent; the band must not be 2x coarser
    assert global_max(comm, size[inside]) < 1.6 * 0.01
    assert -global_max(comm, -size[far]) > 0.5 * 0.1 if comm.allreduce(far.sum()) else True
    count = msh.topology.index_map(2).size_global
    uniform = meshing.rectangle(comm, 1.0, 1.0, 0.1).mesh.topology.index_map(2).size_global
    assert count > 5 * uniform


def test_embedded_segment_is_a_line_of_nodes(comm):
    domain = meshing.rectangle(comm, 1.0, 1.0, 0.05, embedded=(((0.25, 0.4), (0.75, 0.4)),))
    x = domain.mesh.geometry.x
    owned = domain.mesh.geometry.index_map().size_local
    x = x[:owned]
    on_line = x[(np.abs(x[:, 1] - 0.4) < 1e-12) & (x[:, 0] > 0.1) & (x[:, 0] < 0.9)]
    xs = np.sort(np.concatenate(comm.allgather(on_line[:, 0])))
    xs = np.unique(np.round(xs, 12))
    assert xs[0] == pytest.approx(0.25) and xs[-1] == pytest.approx(0.75)
    assert np.diff(xs).max() < 1.5 * 0.05  # nodes all along it, about one mesh size apart


def test_structured_mesh_refuses_refinement(comm):
    band = meshing.Refinement((0.3, 0.5), (0.7, 0.5), 0.01, 0.02)
    with pytest.raises(ValueError, match="unstructured"):
        meshing.rectangle(comm, 1.0, 1.0, 0.1, structured=True, refinements=(band,))


def test_traction_ramp_is_followed_exactly():
    E, nu, H = 1e10, 0.2, 0.5
    N0, rate, end = -1e6, -2e5, 3.0
    table = {
        "domain": {"width": 1.0, "height": H, "mesh_size": 0.125},
        "rock": {"young_modulus": E, "poisson_ratio": nu, "biot_coefficient": 0.0},
        "time": {"end": end, "dt": 1.0},
        "boundary": {"bottom": {"mechanical": "roller"}, "left": {"mechanical": "roller"},
                     "top": {"mechanical": "traction", "normal_stress": N0,
                             "normal_stress_rate": rate}},
    }
    result = hfcoupled.run(config.from_dict(table), quiet=True)
    sigma = -(N0 + rate * np.asarray(result.timeseries.column("time")))
    assert np.allclose(result.timeseries.column("normal_stress_top"), -sigma)
    u = result.problem.displacement()
    top = PointSampler(result.problem.domain.mesh, [[0.3, H], [0.9, H]])(u)
    # uniaxial plane-strain stress σ_yy = σ: u_y(top) = σ H / E', u_x = −ν(1+ν) σ x / E
    expected = sigma[-1] * H * (1 - nu**2) / E
    assert np.allclose(top[:, 1], expected, rtol=1e-9)
    assert np.allclose(top[:, 0], -nu * (1 + nu) * sigma[-1] / E * np.array([0.3, 0.9]),
                       rtol=1e-9)


def pressurised_crack(pressure):
    table = {
        "domain": {"width": 1.0, "height": 1.0, "mesh_size": 0.1,
                   "refinements": [{"start": [0.3, 0.5], "end": [0.7, 0.5],
                                    "mesh_size": 0.01, "width": 0.06}]},
        "rock": {"young_modulus": 1e10, "poisson_ratio": 0.2, "biot_coefficient": 0.0,
                 "critical_energy_release_rate": 100.0, "tensile_strength": 5e6},
        "damage": {"model": "local", "length_scale": 0.02, "crack_pressure": pressure,
                   "initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]}]},
        "time": {"end": 1.0, "dt": 1.0},
        "boundary": {"bottom": {"mechanical": "roller"}, "left": {"mechanical": "roller"}},
    }
    case = config.from_dict(table)
    problem, field = simulation.build_problem(case)
    problem.apply_load()
    return case, problem, field


def test_pressurised_band_satisfies_clapeyron(comm):
    """Below the critical pressure (0.3 of Griffith's) nothing grows: one solve, d fixed."""
    a, p = 0.1, 0.3 * analytical.griffith_critical_stress(1e10 / 0.96, 100.0, 0.1)
    case, problem, field = pressurised_crack(p)
    u, _ = ufl.split(problem.state)
    d, model = field.d, field.model
    positive, negative = damage.strain_energy_split(
        problem.total_strain(u), 1e10, 0.2, model.split, model.compression_factor)
    stored = comm.allreduce(fem.assemble_scalar(fem.form(
        (model.degradation(d) * positive + negative) * ufl.dx)), op=MPI.SUM)
    volume = -comm.allreduce(fem.assemble_scalar(fem.form(
        ufl.inner(u, ufl.grad(d)) * ufl.dx)), op=MPI.SUM)
    assert volume > 0  # the band opens under the pressure
    assert stored == pytest.approx(0.5 * p * volume, rel=1e-8)
    # Sneddon's order of magnitude only: −∫ u·∇d measures the opening of a band of a/ℓ = 5
    # as 0.7 of the sharp crack's (u varies across the band); a factor-2 error in the load
    # would leave this range. The opening at resolution is issue #4's Sneddon verification.
    sneddon = 2 * np.pi * p * a**2 / (1e10 / 0.96)
    assert 0.5 * sneddon < volume < 1.5 * sneddon


def test_an_embedded_refinement_is_a_line_of_nodes_through_an_initial_crack(comm):
    """domain.refinements[i].embed: the band's axis becomes mesh edges, also where it overlaps
    an initial crack (embedded too); without embed only the crack is a line of nodes."""
    def nodes_on_axis(embed):
        case = config.from_dict({
            "domain": {"width": 1.0, "height": 1.0, "mesh_size": 0.1, "refinements": [
                {"start": [0.2, 0.5], "end": [0.8, 0.5], "mesh_size": 0.02, "width": 0.04,
                 "embed": embed}]},
            "damage": {"model": "local", "length_scale": 0.04,
                       "initial_cracks": [{"start": [0.4, 0.5], "end": [0.6, 0.5]}]},
            "boundary": {"bottom": {"mechanical": "fixed"}}})
        problem, _ = simulation.build_problem(case, comm)
        msh = problem.domain.mesh
        x = msh.geometry.x[: msh.geometry.index_map().size_local]
        on = x[(np.abs(x[:, 1] - 0.5) < 1e-12) & (x[:, 0] > 0.05) & (x[:, 0] < 0.95), 0]
        return np.unique(np.round(np.concatenate(comm.allgather(on)), 12))

    xs = nodes_on_axis(True)
    assert xs[0] == pytest.approx(0.2) and xs[-1] == pytest.approx(0.8)
    assert np.diff(xs).max() < 1.5 * 0.02
    plain = nodes_on_axis(False)
    assert plain.min() == pytest.approx(0.4) and plain.max() == pytest.approx(0.6)
