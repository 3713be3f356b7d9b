"""Natural fractures (case key ``natural_fractures``): seeded damage, weak bands, a bar that
breaks in its weak band at the strength the AT1 relation predicts.

The profile and G_c checks use a polyline with a corner, (0.1, 0.1) – (0.2, 0.2) – (0.34, 0.2)
in a 0.4 m square, crossed at (0.3, 0.2) by a vertical initial crack, on a gmsh mesh with
h = ℓ/4 within 3ℓ of the polyline. They are sampled (PointSampler) on lines across its two
segments, far (> 2ℓ) from the corner and the crack, so that one segment sets the value there.
"""

import json

import numpy as np
import pytest
from mpi4py import MPI

import hfcoupled
from hfcoupled import config, damage, natural_fractures
from hfcoupled.metrics import PointSampler
from hfcoupled.simulation import build_problem, property_multipliers

GC, E = 100.0, 1.0e10   # J/m², Pa
ELL = 0.02              # m
H = ELL / 4             # m, mesh size along the polyline
POLYLINE = [[0.1, 0.1], [0.2, 0.2], [0.34, 0.2]]
CRACK = {"start": [0.3, 0.12], "end": [0.3, 0.28]}
# signed distances across the polyline (m); an even count keeps the points off the polyline,
# where a DG0 value would depend on which of the two cells the point is attributed to
ACROSS = np.linspace(-3 * ELL, 3 * ELL, 40)
LINES = [np.array([0.15, 0.15]) + ACROSS[:, None] * np.array([1.0, -1.0]) / np.sqrt(2),
         np.c_[np.full_like(ACROSS, 0.24), 0.2 + ACROSS]]


def polyline_case(flaw: dict, **sections) -> config.Case:
    refine = [{"start": a, "end": b, "mesh_size": H, "width": 3 * ELL}
              for a, b in zip(POLYLINE[:-1], POLYLINE[1:])]
    return config.from_dict({
        "domain": {"width": 0.4, "height": 0.4, "mesh_size": 0.05, "refinements": refine},
        "rock": {"critical_energy_release_rate": GC, "young_modulus": E},
        "damage": {"model": "local", "length_scale": ELL, "initial_cracks": [CRACK]},
        "natural_fractures": [{"points": POLYLINE, **flaw}],
        "boundary": {"bottom": {"mechanical": "fixed"}}, **sections})


def sampled_damage(case, comm):
    problem, field = build_problem(case, comm)
    mesh = problem.domain.mesh
    return ([PointSampler(mesh, points)(field.d) for points in LINES],
            PointSampler(mesh, POLYLINE + [[0.15, 0.15], [0.27, 0.2], [0.3, 0.2]])(field.d),
            field)


@pytest.mark.serial
@pytest.mark.parametrize("d0", [1.0, 0.6])
def test_damage_seed_is_d0_times_the_optimal_profile(d0):
    lines, on_polyline, field = sampled_damage(polyline_case({"seed": "damage", "damage": d0}),
                                               MPI.COMM_WORLD)
    r = np.abs(ACROSS)
    expected = d0 * np.where(r < 2 * ELL, (1 - r / (2 * ELL)) ** 2, 0.0)  # AT1
    # P1 interpolation of a parabola of curvature d0/(2ℓ²) across the polyline: at most
    # h_e²/8 times it over an edge h_e <= 1.5 h (gmsh), i.e. 0.0088 d0 (measured 0.0036 d0).
    # Without the polyline embedded as mesh edges the kink at r = 0 falls inside cells and
    # the error is 0.04-0.1 d0 on this mesh.
    for values in lines:
        assert np.abs(values - expected).max() <= d0 * (1.5 * H) ** 2 / (16 * ELL**2)
    # on the polyline (mesh edges, vertices included) d = d_0; at the crossing the crack's 1
    assert on_polyline[:-1] == pytest.approx(np.full(5, d0), abs=1e-12)
    assert on_polyline[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.all(field.lower.x.array == field.d.x.array)  # the irreversibility bound


def test_damage_seed_is_the_same_on_one_and_two_ranks():
    if MPI.COMM_WORLD.size < 2:
        pytest.skip("compares a parallel build with a serial one: run under mpiexec -n 2")
    case = polyline_case({"seed": "damage", "damage": 0.6})
    parallel, serial = (sampled_damage(case, comm) for comm in (MPI.COMM_WORLD, MPI.COMM_SELF))
    for a, b in zip(parallel[0] + [parallel[1]], serial[0] + [serial[1]]):
        assert np.allclose(a, b, rtol=0.0, atol=1e-12)


@pytest.mark.serial
@pytest.mark.parametrize("heterogeneous", [False, True])
def test_weak_band_multiplies_gc_within_two_length_scales(heterogeneous):
    factor = 0.3
    case = polyline_case({"seed": "weak", "toughness_factor": factor}, heterogeneity={
        "fields": ["G_c"] if heterogeneous else [], "seed": 4})
    problem, field = build_problem(case)
    mesh = problem.domain.mesh
    gc = field.model.energy_release_rate
    weibull = property_multipliers(case, mesh).get("G_c")
    assert field.model.length_scale == ELL  # the band keeps ℓ
    # a cell's midpoint is within 1.5 h of any point of it: points nearer the band edge 2ℓ
    # than that may fall in a cell on either side
    r = np.abs(ACROSS)
    inside, outside = r <= 2 * ELL - 1.5 * H, r >= 2 * ELL + 1.5 * H
    for points in LINES:
        sampler = PointSampler(mesh, points)
        nominal = GC * (sampler(weibull) if heterogeneous else 1.0)
        ratio = sampler(gc) / nominal
        assert ratio[inside] == pytest.approx(np.full(inside.sum(), factor), rel=1e-12)
        assert ratio[outside] == pytest.approx(np.ones(outside.sum()), rel=1e-12)
    assert field.max_damage() == pytest.approx(1.0)  # the crack; a weak band has no damage
    assert PointSampler(mesh, LINES[0])(field.d).max() == 0.0


@pytest.mark.serial
def test_distance_to_a_polyline():
    segments = natural_fractures.NaturalFracture(tuple(map(tuple, POLYLINE)), "weak").segments
    x = np.array([[0.15, 0.15], [0.1, 0.0], [0.25, 0.3], [0.4, 0.2], [0.2, 0.25]])
    assert natural_fractures.distance_to_segments(x, segments) == pytest.approx(
        [0.0, 0.1, 0.1, 0.06, 0.05], abs=1e-15)


# A 0.2 m × 0.02 m bar of dry rock pulled on its right side (as in tests/test_damage.py), with
# a weak band across its middle. Its stress is uniaxial and uniform, σ = E' u/L, until the
# weakest cells break: with ℓ kept and G_c × f in the band, the AT1 strength there is
# sqrt(3 f G_c E'/(8 ℓ)) = sqrt(f) T, so the bar's peak drops from T to sqrt(f) T (0.5 T for
# f = 0.25; a factor on T itself would give 0.25 T).
T, NU = 5.0e6, 0.2
WIDTH, HEIGHT = 0.2, 0.02


@pytest.mark.serial
def test_bar_breaks_in_its_weak_band_at_sqrt_factor_times_the_strength(shared_tmp_path):
    factor = 0.25
    expected = np.sqrt(factor) * T
    onset = expected * WIDTH / damage.plane_strain_modulus(E, NU)  # m, end of the elastic stage
    rate = 1.3e-4  # m/s
    end = 1.2 * onset / rate
    result = hfcoupled.run(config.from_dict({
        "domain": {"width": WIDTH, "height": HEIGHT, "mesh_size": 0.004, "structured": True},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "tensile_strength": T, "critical_energy_release_rate": GC},
        "damage": {"model": "local"},
        "natural_fractures": [{"points": [[WIDTH / 2, 0.0], [WIDTH / 2, HEIGHT]],
                               "seed": "weak", "toughness_factor": factor}],
        "time": {"end": end, "dt": end / 40},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"},
                     "right": {"mechanical": "displacement", "displacement_rate": rate}},
    }), output_dir=shared_tmp_path / "bar", quiet=True)
    summary = result.summary
    assert json.loads((shared_tmp_path / "bar" / "summary.json").read_text()) == summary
    assert (shared_tmp_path / "bar" / "fields" / "properties.bp").is_dir()  # the band's G_c
    assert (shared_tmp_path / "bar" / "damage.png").stat().st_size > 0  # the damage at the end
    ell = summary["damage"]["length_scale_m"]
    peak = summary["damage"]["peak_force_right_N_per_m"] / HEIGHT
    # the peak is the last elastic step below the onset: within one load increment, 3 %
    # (measured 1.0 % below: the 33rd step is at 0.99 of the onset)
    assert expected * (1 - 0.03) <= peak <= expected * (1 + 1e-9)
    d = PointSampler(result.problem.domain.mesh, [[WIDTH / 2, HEIGHT / 2], [0.02, HEIGHT / 2],
                                                  [0.18, HEIGHT / 2]])(result.problem.damage)
    assert d[0] > 0.99 and d[1] == 0.0 and d[2] == 0.0  # broken in the band, intact outside
    seeded = summary["natural_fractures"]
    assert seeded["count"] == 1 and seeded["weak"]["count"] == 1
    assert seeded["total_length_m"] == pytest.approx(HEIGHT)
    assert seeded["weak"]["band_half_width_m"] == pytest.approx(2 * ell)
    # the band's cells: those with midpoints within 2ℓ, i.e. 4ℓ × H up to a cell (h = 4 mm)
    # on each side
    assert seeded["weak"]["band_area_m2"] == pytest.approx(4 * ell * HEIGHT, abs=0.004 * HEIGHT)


@pytest.mark.serial
def test_weak_band_goes_with_fluid_flow_in_the_fracture():
    """A short injection into a crack band (the coarse plate of tests/test_hydraulic.py) with a
    weak natural fracture across its path: the run keeps its fluid mass, and the band is in
    the G_c the damage sees. (Whether the fracture then enters the band is for a study.)"""
    a, ell, c = 0.1, 0.02, 1.0  # m: crack half-length, ℓ, plate centre
    flaw = {"points": [[c + a + 3 * ell, c - 0.2], [c + a + 3 * ell, c + 0.2]], "seed": "weak",
            "toughness_factor": 0.2}
    result = hfcoupled.run(config.from_dict({
        "domain": {"width": 2 * c, "height": 2 * c, "mesh_size": c / 4,
                   "refinements": [{"start": [c - 2 * a, c], "end": [c + 2 * a, c],
                                    "mesh_size": ell / 2, "width": 3 * ell}]},
        "rock": {"young_modulus": 19.2e9, "poisson_ratio": 0.2, "biot_coefficient": 0.0,
                 "fracture_toughness": 0.52e6, "permeability": 1e-20},
        "damage": {"model": "local", "length_scale": ell,
                   "initial_cracks": [{"start": [c - a, c], "end": [c + a, c]}]},
        "natural_fractures": [flaw],
        "fracture": {"flow": "lubrication", "initial_pressure": 0.5e6},
        "wells": [{"position": [c, c], "rate": 1e-4}],
        "time": {"end": 3e-3, "dt": 1e-3, "scheme": "backward_euler"},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"}},
    }), quiet=True)
    assert np.abs(result.timeseries.column("mass_balance_error")).max() < 1e-3  # issue #4
    gc_rock = result.case["rock.critical_energy_release_rate"]
    # 0.03 m off the crack line, where h = ℓ/2: a point 1 mm beyond the polyline lies in a
    # cell of the band, one 0.1 m = 5ℓ before it in the rock's
    x_band = c + a + 3 * ell
    sampler = PointSampler(result.problem.domain.mesh,
                           [[x_band + 0.001, c + 0.03], [x_band - 0.1, c + 0.03]])
    gc = sampler(result.problem.damage_model.energy_release_rate)
    assert gc == pytest.approx([0.2 * gc_rock, gc_rock], rel=1e-12)
    assert result.summary["natural_fractures"]["weak"]["count"] == 1
