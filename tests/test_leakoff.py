"""Coupled leak-off λ_L (p_f − p̄_m): the fluid that leaves Γ_h enters the matrix
(hfcoupled/coupling.py, HydraulicFracture; hfcoupled/lubrication.py).

A short injection (tests/test_hydraulic.py's plate, 3 steps of 1 ms, the last two BDF2) into a
crack in a permeable matrix (k = 1e-15 m², α = 0: the matrix stores p_m/M) with
λ_L = 1e-9 m/(Pa s), so that about 80 % of the injected volume leaks off.
"""

import numpy as np
import pytest
import ufl
from mpi4py import MPI

import hfcoupled
from dolfinx import fem
from hfcoupled import config

from test_hydraulic import plate

COEFFICIENT = 1e-9   # λ_L, m/(Pa s)


@pytest.fixture(scope="module")
def leaking_run():
    table = plate(leakoff__model="coupled", leakoff__coefficient=COEFFICIENT,
                  rock__permeability=1e-15)
    table["time"]["scheme"] = "bdf2"
    return hfcoupled.run(config.from_dict(table), quiet=True)


def test_the_matrix_stores_what_the_fracture_lost(leaking_run):
    """∫ ζ dx, ζ = α div u + (p_m − p_0)/M, computed from the final state, against the
    fracture's books: injected + initial − stored (the timeseries) and the leaked volume.
    Exact bookkeeping (no-flow sides, the source the scheme's difference of the cumulative
    leak, BDF2 included) makes them equal to the Newton's tolerance; measured 3e-15."""
    problem, ts = leaking_run.problem, leaking_run.timeseries
    comm = problem.comm
    content = comm.allreduce(fem.assemble_scalar(fem.form(
        problem._fluid_content_of(problem.state) * ufl.dx)), op=MPI.SUM)
    injected, stored = ts.column("injected_volume"), ts.column("fracture_volume")
    lost = injected[-1] + stored[0] - stored[-1]
    assert 0.5 * injected[-1] < lost < injected[-1]   # most of it leaked, some opened the crack
    assert content == pytest.approx(lost, rel=1e-9, abs=0)
    assert content == pytest.approx(ts.column("leaked_volume")[-1], rel=1e-9, abs=0)
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-10


def test_the_pore_pressure_rises_next_to_the_fracture_only(leaking_run):
    """p_m rises in the band around Γ_h (within fracture.reach) to a fair fraction of p_f
    there, stays below the largest p_f, and does not reach 0.25 m from the crack: the
    diffusion length sqrt(k M t/μ) is 5 mm after 3 ms (measured: 0.75 MPa in the band,
    p_f up to 2.45 MPa, 7e-5 Pa beyond 0.25 m)."""
    problem = leaking_run.problem
    comm = problem.comm
    p_m = problem.pore_pressure()
    y = p_m.function_space.tabulate_dof_coordinates()[:, 1] - 1.0
    owned = p_m.function_space.dofmap.index_map.size_local
    near = comm.allreduce(p_m.x.array[:owned][np.abs(y[:owned]) < problem.reach].max(initial=0.0),
                          op=MPI.MAX)
    far = comm.allreduce(np.abs(p_m.x.array[:owned][np.abs(y[:owned]) > 0.25]).max(initial=0.0),
                         op=MPI.MAX)
    p_f = np.array(leaking_run.fracture["fracture_pressure"])
    assert 0.1 * p_f.max() < near < p_f.max()
    assert far < 1e-6 * near


def test_the_leak_is_the_coefficient_times_the_pressure_difference(leaking_run):
    """On uniform pressures p_f = P, p_m = P_m (set by hand) every vertex leaks
    Δt λ_L L_i (P − P_m): p̄_m is a weighted mean (its weights sum to one at every vertex),
    so the whole Γ_h leaks Δt λ_L |Γ_h| (P − P_m); and the source the matrix receives, Cᵀ leak,
    sums to the same volume and sits at pore-pressure dofs only."""
    problem = leaking_run.problem
    comm, G, dt = problem.comm, problem.pressure_scale, 1e-3
    pressure, matrix = 2e6, 0.5e6
    problem.flow.pressure.x.array[:] = pressure
    problem.state.x.array[problem._p_dofs] = matrix / G
    leak = problem.flow.leaked(0.0, dt, problem._matrix_pressure())
    lumped = problem.flow.lumped
    assert np.allclose(leak, dt * COEFFICIENT * lumped * (pressure - matrix), rtol=1e-12, atol=0)
    total = comm.allreduce(leak.sum(), op=MPI.SUM)
    length = problem.gamma.length
    assert total == pytest.approx(dt * COEFFICIENT * length * (pressure - matrix), rel=1e-12)
    assert problem.time - problem._t_old == pytest.approx(dt, rel=1e-12)   # the last step
    source = problem._distributed_leak()
    assert comm.allreduce(source.sum(), op=MPI.SUM) == pytest.approx(total, rel=1e-12)
    displacement = np.setdiff1d(np.arange(len(source)), problem._p_dofs)
    assert (source[displacement] == 0).all()
