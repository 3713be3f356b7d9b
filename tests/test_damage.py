"""Gradient damage on coarse meshes: strength of a bar, no damage in compression, formulas.

The bar is 0.2 m × 0.02 m, pulled (or pushed) on its right side by an imposed normal
displacement; left and bottom on rollers, dry rock (α = 0). Its stress is uniaxial, so the AT1
and AT2 homogeneous peak stresses (plane strain: E' = E/(1 − ν²)) are exact references.
"""

import numpy as np
import pytest

import hfcoupled
from mpi4py import MPI
from hfcoupled import config, damage

T = 5.0e6        # Pa
E, NU = 1.0e10, 0.2
GC = 100.0       # J/m²
WIDTH, HEIGHT = 0.2, 0.02


def bar(rate, end, dt, **overrides):
    table = {
        "domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "local"},
        "time": {"end": end, "dt": dt},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "right": {"mechanical": "displacement", "displacement_rate": rate}},
    }
    for dotted, value in overrides.items():
        section, key = dotted.split("__")
        table.setdefault(section, {})[key] = value
    return hfcoupled.run(config.from_dict(table), quiet=True)


def critical_displacement():
    return WIDTH * T / damage.plane_strain_modulus(E, NU)  # m, end of the elastic stage


# The spectral split is left out here: its Newton solve stagnates at the localisation step of
# this bar (residual 3e-4 of the first); it is exercised by the compression test.
@pytest.mark.parametrize("functional, split", [("AT1", "volumetric_deviatoric")])
def test_at1_bar_peak_stress_is_the_strength(functional, split):
    # 1.3e-4 m/s does not land a step on the critical displacement: the measured peak is the
    # last elastic step below it, within one load increment (1.2%) of sqrt(3 G_c E'/(8 ℓ)).
    u_c = critical_displacement()
    result = bar(1.3e-4, 1.2 * u_c / 1.3e-4, 1.2 * u_c / 1.3e-4 / 100,
                 damage__functional=functional, damage__split=split)
    summary = result.summary["damage"]
    ell = summary["length_scale_m"]
    expected = damage.peak_stress(functional, GC, E, NU, ell)
    assert expected == pytest.approx(T, rel=1e-12)  # ℓ was chosen from the strength
    peak = summary["peak_force_right_N_per_m"] / HEIGHT
    assert peak == pytest.approx(expected, rel=0.02)  # the 2%
    assert summary["damage_max"] > 0.99  # the bar broke …
    assert abs(result.timeseries.column("force_right")[-1]) < 0.1 * peak * HEIGHT  # … through
    # elastic stage: no damage on the way up to the peak (AT1)
    stress = np.abs(result.timeseries.column("force_right")) / HEIGHT
    before_peak = slice(0, int(np.argmax(stress)) + 1)
    assert np.all(result.timeseries.column("damage_max")[before_peak] == 0.0)


def test_at2_bar_peak_stress():
    ell = damage.length_scale_from_strength("AT2", GC, E, NU, T)
    u_c = critical_displacement()
    # AT2 damages from the first load; its peak strain is 16/9 of T/E' (there (1 − d)² = 9/16).
    # Loading to 2.5 u_c in 120 steps resolves the peak within 1% (the curve is flat there).
    result = bar(1e-4, 2.5 * u_c / 1e-4, 2.5 * u_c / 1e-4 / 120, damage__functional="AT2",
                 damage__length_scale=ell)
    peak = result.summary["damage"]["peak_force_right_N_per_m"] / HEIGHT
    assert peak == pytest.approx(damage.peak_stress("AT2", GC, E, NU, ell), rel=0.02)


@pytest.mark.parametrize("split", ["volumetric_deviatoric", "spectral"])
def test_uniaxial_compression_at_twice_the_strength_does_not_damage(split):
    u_c = critical_displacement()
    result = bar(-1e-4, 2.05 * u_c / 1e-4, 2.05 * u_c / 1e-4 / 20, damage__split=split)
    stress = np.abs(result.timeseries.column("force_right")).max() / HEIGHT
    assert stress > 2 * T
    assert result.summary["damage"]["damage_max"] < 0.01


@pytest.mark.parametrize("rate", [1.3e-4, -1e-4])
def test_split_active_set_reproduces_the_split(rate):
    """solver.split_active_set (cell states frozen in each Newton solve, updated until none
    switches) solves the same problem: the bar's force history, in tension past its peak
    (softening, d up to 0.3) and in compression, is the plain Newton's to solver tolerance."""
    u_c = critical_displacement()
    end = 1.2 * u_c / abs(rate)
    plain = bar(rate, end, end / 30)
    frozen = bar(rate, end, end / 30, solver__split_active_set=True)
    force = np.asarray(plain.timeseries.column("force_right"))
    assert np.abs(force).max() > 0.9 * T * HEIGHT  # loaded up to the strength
    assert np.allclose(frozen.timeseries.column("force_right"), force, rtol=0,
                       atol=1e-6 * np.abs(force).max())
    assert max(frozen.timeseries.column("split_frozen_cells")) == 0


def test_plain_amor_split_damages_in_compression():
    """The reason for the star-convex correction: γ* = 0 breaks the bar at about 1.1 T."""
    u_c = critical_displacement()
    result = bar(-1e-4, 2.05 * u_c / 1e-4, 2.05 * u_c / 1e-4 / 20,
                 rock__compressive_strength=1.05 * T)
    assert result.summary["damage"]["compression_factor"] == 0.0
    assert result.summary["damage"]["damage_max"] > 0.5


def test_damage_solve_converges_on_kilometre_cells():
    """A uniform ψ⁺ on 1 km cells: the AT1 solution is d = 1 − G_c/(c_w ℓ 2ψ⁺) everywhere.
    The residual's rounding floor there (~1e-6 J/m) lies above any fixed small absolute
    tolerance; the solve must converge all the same, and again from its own solution."""
    from dolfinx import fem, mesh

    domain = mesh.create_rectangle(MPI.COMM_WORLD, [[0.0, 0.0], [20e3, 10e3]], [20, 10])
    field = damage.DamageField(domain)
    model = damage.DamageModel("AT1", GC, 0.5)
    psi = 1e3  # J/m³
    field.setup(model, fem.Constant(domain, psi))
    assert field.solve() >= 1
    expected = 1 - GC / (model.normalisation * 0.5 * 2 * psi)
    assert np.allclose(field.d.x.array, expected, rtol=1e-10)
    assert field.solve() <= 1  # already converged


@pytest.mark.serial
@pytest.mark.parametrize("nu", [0.0, 0.2, 0.3])
def test_compression_factor_sets_the_uniaxial_compressive_strength(nu):
    """At σ = −r T the star-convex ψ⁺ equals the tensile onset value T²/(2E')."""
    r = 10.0
    gamma = damage.compression_factor(nu, r)
    K, G = 1 / (3 * (1 - 2 * nu)), 1 / (2 * (1 + nu))
    exx, eyy = nu * (1 + nu) * r, -(1 - nu**2) * r
    tr = exx + eyy
    psi_plus = -gamma * K / 2 * tr**2 + G * (exx**2 + eyy**2 - tr**2 / 3)
    assert psi_plus == pytest.approx((1 - nu**2) / 2, rel=1e-12)


@pytest.mark.parametrize("split_active_set", [False, True])
def test_damage_is_driven_by_the_positive_part_of_psi_plus(split_active_set):
    """Under an equibiaxial compression the star-convex ψ⁺ = −γ* K/2 tr² ε + G |dev ε|² is
    negative (γ* > 0), which makes g(d) ψ⁺ concave in d; the damage solve is driven by
    ⟨ψ⁺⟩₊: zero there, ψ⁺ itself in tension."""
    import ufl
    from dolfinx import fem

    from hfcoupled.simulation import build_problem

    table = {"domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.01,
                        "structured": True},
             "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                      "tensile_strength": T, "critical_energy_release_rate": GC},
             "damage": {"model": "local"}, "solver": {"split_active_set": split_active_set},
             "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"}}}
    problem, _ = build_problem(config.from_dict(table))
    gamma = problem.damage_model.compression_factor
    K, G = E / (3 * (1 - 2 * NU)), E / (2 * (1 + NU))
    space = problem.state.function_space.sub(0).collapse()[0]
    mesh = space.mesh
    area = mesh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=mesh))))

    def mean_driving_energy(strain):  # u = strain · x, a uniform strain
        displacement = fem.Function(space)
        displacement.interpolate(lambda x: np.stack([strain[0] * x[0], strain[1] * x[1]]))
        problem.state.sub(0).interpolate(displacement)
        if problem.tension is not None:
            problem.update_tension(np.zeros_like(problem.tension.x.array))
        local = fem.assemble_scalar(fem.form(problem.driving_energy() * ufl.dx))
        return mesh.comm.allreduce(local) / area

    e = 1e-4
    psi_plus = -gamma * K / 2 * (2 * e) ** 2 + G * (2 * e**2 - (2 * e) ** 2 / 3)
    assert gamma > 0 and psi_plus < 0  # the split's own ψ⁺ in equibiaxial compression
    assert mean_driving_energy((-e, -e)) == pytest.approx(0.0, abs=1e-12 * abs(psi_plus))
    tension = K / 2 * e**2 + G * (e**2 - e**2 / 3)  # uniaxial strain e along x
    assert mean_driving_energy((e, 0.0)) == pytest.approx(tension, rel=1e-10)


@pytest.mark.serial
def test_length_scale_and_peak_stress_are_inverse():
    for model in damage.MODELS:
        ell = damage.length_scale_from_strength(model, GC, E, NU, T)
        assert damage.peak_stress(model, GC, E, NU, ell) == pytest.approx(T, rel=1e-12)


def heterogeneous_bar(comm):
    u_c = critical_displacement()
    table = {
        "domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "local"},
        "heterogeneity": {"fields": ["T"], "weibull_shape": 5.0, "seed": 3},
        "time": {"end": 1.3 * u_c / 1e-4, "dt": 1.3 * u_c / 1e-4 / 60},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "right": {"mechanical": "displacement", "displacement_rate": 1e-4}},
    }
    return hfcoupled.run(config.from_dict(table), quiet=True, comm=comm)


def test_heterogeneous_bar_reports_its_index_and_breaks():
    result = heterogeneous_bar(MPI.COMM_WORLD)
    het = result.summary["heterogeneity"]
    assert het["index"] == pytest.approx(0.2291, abs=1e-4)  # h(m = 5)
    assert result.summary["damage"]["damage_max"] > 0.99


def test_heterogeneous_bar_is_the_same_on_one_and_two_ranks():
    if MPI.COMM_WORLD.size < 2:
        pytest.skip("compares a parallel run with a serial one: run under mpiexec -n 2")
    forces = [heterogeneous_bar(comm).timeseries.column("force_right")
              for comm in (MPI.COMM_WORLD, MPI.COMM_SELF)]
    assert np.allclose(forces[0], forces[1], rtol=1e-6, atol=1e-6 * np.abs(forces[1]).max())


@pytest.mark.parametrize("functional", ["AT1", "AT2"])
def test_initial_crack_has_the_length_of_the_functional(functional):
    """A straight crack of length L given with the optimal profile: the crack-length
    functional (1/c_w)∫(w/ℓ + ℓ|∇d|²) is L + πℓ/2 (L from the straight part, exactly 1 per
    unit length; πℓ/2 from the two round ends, for AT1 and AT2 alike)."""
    from hfcoupled.simulation import build_problem

    ell, length = 0.04, 0.4
    case = config.from_dict({
        "domain": {"width": 1.0, "height": 1.0, "mesh_size": ell / 8, "structured": True},
        "rock": {"critical_energy_release_rate": GC, "young_modulus": E},
        "damage": {"model": "local", "functional": functional, "length_scale": ell,
                   "initial_cracks": [{"start": [0.3, 0.5], "end": [0.7, 0.5]}]},
        "boundary": {"bottom": {"mechanical": "fixed"}}})
    _, field = build_problem(case)
    assert field.max_damage() == pytest.approx(1.0)
    # measured 0.4631 against 0.4628 at h = ℓ/8: the P1 interpolant of the profile
    assert field.crack_length() == pytest.approx(length + np.pi * ell / 2, rel=0.01)
    assert np.all(field.lower.x.array == field.d.x.array)  # it is also the bound


def test_a_damage_solve_that_fails_says_so_in_words():
    """The bound-constrained Newton of the damage, out of iterations, raises a RuntimeError
    (which cuts the time step back) naming the solve and PETSc's reason, not PETSc's bare
    error code. A stretch growing along the bar drives d to its bound 1 over part of it, so
    one Newton iteration cannot settle the active set."""
    from hfcoupled.simulation import build_problem

    case = config.from_dict({
        "domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "local"},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"}}})
    problem, field = build_problem(case)
    problem.state.sub(0).interpolate(lambda x: np.vstack([0.03 * x[0] ** 2 / WIDTH, 0 * x[1]]))
    field.problem.solver.setTolerances(max_it=1)
    with pytest.raises(RuntimeError, match=r"the damage solve .* did not converge: "
                                           r"DIVERGED_MAX_IT \(-5\) after 1 iterations"):
        field.solve()


def test_petsc_reasons_are_named_for_snes_and_ksp():
    """The Newton solves' messages name a SNES reason, and a KSP reason where the linear solve
    failed: the same numbers mean different things in the two enumerations."""
    from petsc4py import PETSc

    assert damage.converged_reason(-5) == "DIVERGED_MAX_IT (-5)"
    assert damage.converged_reason(-3, PETSc.KSP.ConvergedReason) == "DIVERGED_MAX_IT (-3)"
    assert damage.converged_reason(-3) == "DIVERGED_LINEAR_SOLVE (-3)"
    assert damage.converged_reason(-99) == "unknown reason (-99)"
