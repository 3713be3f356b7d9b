"""solver.fracture_linear = "fieldsplit" and "fieldsplit_amg": GMRES with a Schur fieldsplit
for the (u, p_m, p_f) Newton of a fluid-driven fracture (hfcoupled.coupling.FIELDSPLIT, LU on
the u block, and FIELDSPLIT_AMG, GAMG with the crack band's LU on it), against MUMPS LU.

The cases are tests/test_hydraulic.py's: a 0.1 Pa s fluid injected for 4 steps into a crack
opened by 0.5 MPa (each vertex's volume all but fixed: the p_f block −G² Δt T is tiny), and
water injected for 3 steps (a faster flow, more Newton iterations per step).
"""

import numpy as np
import pytest

import hfcoupled
import ufl
from dolfinx import fem
from hfcoupled import config, simulation
from test_hydraulic import plate


def viscous():
    table = plate(fluid__viscosity=0.1)
    table["time"] = {"end": 4e-4, "dt": 1e-4, "scheme": "backward_euler"}
    return table


def run(table, solver, **settings):
    table["solver"] = {"fracture_linear": solver, **settings}
    return hfcoupled.run(config.from_dict(table), quiet=True)


def profile(result):
    """p_f (Pa) and w (m) along Γ_h ordered by x: the gathered order may follow the partition."""
    state = result.fracture
    order = np.argsort(np.array(state["vertices"])[:, 0])
    return (np.array(state["fracture_pressure"])[order], np.array(state["aperture"])[order])


#: GMRES iterations per Newton iteration (the time series' linear_iterations over its
#: newton_iterations), measured on 1 and 2 ranks: fieldsplit 15-18; fieldsplit_amg 24-34
#: (viscous), 22-23 (water) alone; on 2 ranks within the whole suite 24-62 (viscous): the
#: count depends on what ran before in the process (51 after tests/test_fracture.py alone,
#: 62 after the files before it; the plate has the same dofs; the cause is not found yet, a
#: different partition, which GAMG's aggregates follow, is suspected). The bound for
#: fieldsplit_amg is therefore a gross one: it separates the band-solve AMG from a
#: preconditioner gone bad (the u block unpreconditioned, or GAMG without the band solve:
#: 440-740 iterations on A_uu alone); its iteration counts are measured in the benchmarks.
KRYLOV_PER_NEWTON = {"fieldsplit": (5, 25), "fieldsplit_amg": (10, 150)}


@pytest.mark.parametrize("case", [viscous, plate], ids=["viscous", "water"])
def test_fieldsplit_gives_the_mumps_solution(case):
    """Both Newtons take the same iterations, and their states agree to 1e-8: each GMRES solve
    ends at a relative residual of solver.rtol = 1e-10, the Newton updates then differ by
    about that times the condition of the Jacobian's blocks, and the Newton, contracting, does
    not amplify it (measured 1e-13 on p_f, 1e-14 on w and the well pressure, on 1 and 2
    ranks, with either preconditioner). A wrong index set (a shifted offset on 2 ranks) gives
    an O(1) difference or no convergence."""
    reference = run(case(), "mumps")
    ref = reference.timeseries
    assert np.array_equal(ref.column("linear_iterations"), ref.column("newton_iterations"))
    for solver, (fewest, most) in KRYLOV_PER_NEWTON.items():
        result = run(case(), solver)
        ts = result.timeseries
        newton = ts.column("newton_iterations")
        assert np.array_equal(newton, ref.column("newton_iterations")), solver
        assert np.array_equal(ts.column("cutbacks"), np.zeros(len(newton))), solver
        for name in ("well_pressure_0", "fracture_volume"):
            assert np.allclose(ts.column(name), ref.column(name), rtol=1e-8, atol=0), (
                solver, name)
        # (injected − stored)/injected: round-off in both (measured 4e-15)
        assert np.allclose(ts.column("mass_balance_error"), ref.column("mass_balance_error"),
                           rtol=0, atol=1e-10), solver
        for values, expected in zip(profile(result), profile(reference)):
            assert np.allclose(values, expected, rtol=0, atol=1e-8 * np.abs(expected).max()), (
                solver)
        linear = ts.column("linear_iterations")[1:] / newton[1:]  # step 0: t = 0+, (u, p_m) LU
        assert np.all(linear > fewest) and np.all(linear <= most), (solver, linear)


@pytest.mark.parametrize("solver", ["fieldsplit", "fieldsplit_amg"])
def test_fieldsplit_index_sets_partition_the_rows_of_the_monolithic_vector(comm, solver):
    """u and (p_m, p_f) are disjoint and cover the owned rows of the (u, p_m, p_f) vector,
    whose rows on a rank start after those of the lower ranks' u, p_m and p_f (not at W's).
    fieldsplit_amg: u in node blocks of 2 (x, y) with the rigid-body near-nullspace, and the
    band rows of its BandedAMG are the u dofs where d >= coupling.BAND_DAMAGE."""
    table = viscous()
    table["solver"] = {"fracture_linear": solver}
    problem, field = simulation.build_problem(config.from_dict(table))
    hfcoupled.coupling.staggered(problem, field, problem.apply_load, 1e-4, 200)
    is_u, is_p = problem._index_sets
    start, end = problem._X.getOwnershipRange()
    rows = np.sort(np.concatenate([is_u.getIndices(), is_p.getIndices()]))
    assert np.array_equal(rows, np.arange(start, end))
    n_flow = problem.gamma.num_owned
    assert is_p.getSize() == problem.Q.dofmap.index_map.size_global + comm.allreduce(n_flow)
    assert np.array_equal(is_p.getIndices()[-n_flow:] if n_flow else [],
                          np.arange(end - n_flow, end))
    if solver == "fieldsplit":
        return
    assert is_u.getBlockSize() == 2
    assert is_u.query("nearnullspace") is not None
    band = problem._band_rows()
    dofs = is_u.getIndices()[band] - start  # local W dofs: the state's owned entries first
    V, to_w = problem.V, problem._u_dofs
    at_u = fem.Function(V)
    at_u.interpolate(fem.Expression(ufl.as_vector([problem.damage] * 2),
                                    V.element.interpolation_points))
    d = np.empty(problem._num_owned)
    owned = to_w < problem._num_owned
    d[to_w[owned]] = at_u.x.array[owned]
    assert np.all(d[dofs] >= hfcoupled.coupling.BAND_DAMAGE)
    rest = np.setdiff1d(is_u.getIndices() - start, dofs)
    assert np.all(d[rest] < hfcoupled.coupling.BAND_DAMAGE)
    assert comm.allreduce(band.size) > 0


def test_unconverged_linear_solves_fail_the_step_with_the_krylov_reason():
    """Two GMRES iterations (solver.max_iterations = 2) never reach 1e-10: the SNES stops
    with a linear-solve failure, the step is cut back, and the error names the KSP reason
    by name (−3: the iteration limit; for a SNES −3 is the linear-solve failure itself)."""
    table = viscous()
    table["time"] = {"end": 1e-4, "dt": 1e-4, "scheme": "backward_euler"}
    with pytest.raises(simulation.SimulationError,
                       match=r"DIVERGED_LINEAR_SOLVE \(-3\).*the linear solver failed: "
                             r"DIVERGED_MAX_IT \(-3\)"):
        run(table, "fieldsplit", max_iterations=2)
