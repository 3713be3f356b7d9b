"""The monolithic (u, p_m, p_f) problem of a fluid-driven fracture (hfcoupled.coupling).

Coarse plane-strain plates with an initial crack band through a well: the exact Jacobian
against central differences, the fluid mass balance of a short injection, and the opening of a
crack held at a fixed pressure (Sneddon) — the coarse versions of benchmarks/sneddon.py and the
KGD benchmarks — and the files a run writes of Γ_h (JSON, VTU, PVD).
"""

import json
import math
import re
from pathlib import Path
from xml.etree import ElementTree

import meshio
import numpy as np
import pytest
from mpi4py import MPI

import hfcoupled
from dolfinx import mesh as dmesh
from hfcoupled import analytical, config, coupling, simulation

A, ELL, H = 0.1, 0.02, 0.01                 # m: initial half-length, ℓ, h in the band
E, NU = 19.2e9, 0.2
E_PRIME = E / (1 - NU**2)


def plate(width=2.0, ell=ELL, **extra):
    """A plate of width × width with a crack band of half-length A at its centre, h = ℓ/2."""
    c = width / 2
    table = {
        "domain": {"width": width, "height": width, "mesh_size": width / 8,
                   "refinements": [{"start": [c - 2 * A, c], "end": [c + 2 * A, c],
                                    "mesh_size": ell / 2, "width": 3 * ell}]},
        "rock": {"young_modulus": E, "poisson_ratio": NU, "biot_coefficient": 0.0,
                 "fracture_toughness": 0.52e6, "permeability": 1e-20},
        "damage": {"model": "local", "length_scale": ell,
                   "initial_cracks": [{"start": [c - A, c], "end": [c + A, c]}]},
        "fracture": {"flow": "lubrication", "initial_pressure": 0.5e6},
        "fluid": {"viscosity": 1e-3},
        "wells": [{"position": [c, c], "rate": 1e-4}],
        "time": {"end": 3e-3, "dt": 1e-3, "scheme": "backward_euler"},
        "boundary": {"left": {"mechanical": "roller"}, "bottom": {"mechanical": "roller"}},
        "output": {"plots": False},
    }
    for key, value in extra.items():
        section, name = key.split("__")
        table.setdefault(section, {})[name] = value
    return table


def directional_errors(table, rng, relative=1e-6):
    """|J v − (R(x+v) − R(x−v))/2| / |J v| for v along (u, p_m), p_f, all of x and p_m, on
    the state's rows and the fracture's apart."""
    problem, field = simulation.build_problem(config.from_dict(table))
    hfcoupled.coupling.staggered(problem, field, problem.apply_load, 1e-4, 200)
    problem.commit_step()
    dt = 1e-3
    problem._dt, problem._t_old = dt, problem.time
    if table["time"]["scheme"] == "bdf2":  # as after a step of 2 Δt: θ = Δt/a_0 ≠ Δt
        problem._previous_dt = 2 * dt
    problem._begin_step(dt)
    problem._prepare(drained=True)
    X = problem._X
    problem._pack(X)
    n = problem._num_owned
    X.array[n:] *= 1 + 0.5 * rng.random(len(X.array) - n)   # a non-uniform p_f
    X.array[n:] += 0.1 * X.array[n:].max()
    problem._unpack(X)
    problem._assemble_jacobian(True)
    J = problem._assemble_monolithic()
    fixed = np.concatenate([bc.dof_indices()[0][: bc.dof_indices()[1]]
                            for bc in problem._current_bcs])
    fixed = fixed[fixed < n]
    comm = problem.comm
    errors = []
    pore_pressure = problem._p_dofs[problem._p_dofs < n]
    for block in ("u", "p_f", "all", "p_m"):
        v = X.duplicate()
        v.array[:] = rng.standard_normal(len(v.array))
        if block == "u":
            v.array[n:] = 0
        if block == "p_f":
            v.array[:n] = 0
        if block == "p_m":
            v.array[np.setdiff1d(np.arange(len(v.array)), pore_pressure)] = 0
        v.array[fixed] = 0
        v.scale(relative * X.norm() / v.norm())
        Jv, plus, minus = X.duplicate(), X.duplicate(), X.duplicate()
        J.mult(v, Jv)
        for sign, out in ((1, plus), (-1, minus)):
            Y = X.copy()
            Y.axpy(sign, v)
            problem._snes_residual(None, Y, out)
        plus.axpy(-1, minus)
        plus.scale(0.5)
        plus.axpy(-1, Jv)
        # the state's rows and the fracture's apart (the Biot rows dwarf the flow's), each
        # against at least 1 % of |J v| (a block with no coupling that way, p_m to p_f
        # without leak-off, is round-off against round-off)
        whole = Jv.norm()
        for rows in (slice(0, n), slice(n, None)):
            size, miss = (np.sqrt(comm.allreduce(float(x.array[rows] @ x.array[rows]),
                                                 op=MPI.SUM)) for x in (Jv, plus))
            errors.append(miss / max(size, 1e-2 * whole))
    return errors


@pytest.mark.parametrize("fluid", [{}, {"fluid__rheology": "power_law",
                                        "fluid__power_law_index": 0.6,
                                        "fluid__consistency": 0.05},
                                   {"leakoff__model": "coupled", "leakoff__coefficient": 1e-9,
                                    "rock__permeability": 1e-15},
                                   {"fracture__tip_load": "faces"},
                                   {"time__scheme": "bdf2", "leakoff__model": "coupled",
                                    "leakoff__coefficient": 1e-9, "rock__permeability": 1e-15,
                                    "fracture__tip_load": "caps"},
                                   {"leakoff__model": "carter",
                                    "leakoff__carter_coefficient": 1e-3}])
def test_monolithic_jacobian_is_exact(fluid):
    """Measured at most 6e-8 for perturbations of 1e-8 of the state (seeds 0–7, each fluid):
    round-off of the differences. A missing block (the aperture's dependence of the flow
    term, the face load) is O(1); with fracture.tip_load = caps (the default; faces: the load
    and storage ending at Γ_h's tips), the storage of the band's cap at the tips alone, 2.6e-4.
    Coupled
    leak-off (λ_L = 1e-9 m/(Pa s): about a tenth of the step's storage): without its p_f diagonal
    3e-2 (p_f direction), its ∂R_f/∂p_m 1e-3 and its ∂R_biot/∂p_m 3e-4 (p_m direction), its
    ∂R_biot/∂p_f 7e-3 (p_f direction).
    Perturbations of 1e-6 cross a kink of the damage's energy split for some seeds (3e-4 to
    9e-3 in the (u, p_m) and mixed directions; seed 7 gives 3.4e-3 at 1e-6, 1.1e-3 at 1e-7,
    3e-9 at 1e-8): a kink, not a missing term. BDF2 (θ = Δt/a_0, after a step of 2 Δt): Δt
    in place of θ in the flow's aperture block gives 1.1e-5. Carter leak-off with C_L = 1e-3
    m/s^0.5, where the limiter acts at every vertex (∂leak/∂V from 6 to 10): 1.7e-7; without
    its rows of the storage block, 1.1e-2 (p_f direction)."""
    errors = directional_errors(plate(**fluid), np.random.default_rng(7), relative=1e-8)
    assert max(errors) < 1e-6


def test_initial_pressure_profile_is_set_on_the_initial_fracture():
    """fracture.initial_pressure_profile: p_f at t = 0 at each vertex of the initial Γ_h is
    the profile's at its distance from the well (linear in between, the last value beyond,
    the tips past the drawn crack's end), and the initial fluid volume is the opening it
    gives: less than under the profile's highest pressure everywhere, more than under its
    lowest."""
    profile = [[0.0, 0.6e6], [0.5 * A, 0.45e6], [A, 0.2e6]]
    volumes = {}
    for name, extra in [("profile", {"fracture__initial_pressure_profile": profile}),
                        ("high", {"fracture__initial_pressure": 0.6e6}),
                        ("low", {"fracture__initial_pressure": 0.2e6})]:
        table = plate(**extra)
        if name == "profile":
            del table["fracture"]["initial_pressure"]  # one or the other
        problem, field = simulation.build_problem(config.from_dict(table))
        hfcoupled.coupling.staggered(problem, field, problem.apply_load, 1e-4, 200)
        problem.commit_step()
        volumes[name] = problem.initial_volume
        if name == "profile":
            gamma = problem.gamma
            distance = np.linalg.norm(gamma.points - (1.0, 1.0), axis=1)
            expected = np.interp(distance, *np.array(profile).T)
            assert np.allclose(problem.flow.pressure.x.array, expected, rtol=1e-12, atol=0)
            assert problem.comm.allreduce(int((distance > A).sum())) > 0  # tips past A
    assert volumes["low"] < volumes["profile"] < volumes["high"]


@pytest.mark.parametrize("leakoff", [{"leakoff__model": "none"}, {"leakoff__model": "carter",
                                          "leakoff__carter_coefficient": 1e-6},
                                      {"leakoff__model": "carter",
                                       "leakoff__carter_coefficient": 1e-6,
                                       "leakoff__initial_crack_age": 2e-3},
                                      {"leakoff__model": "coupled",
                                       "rock__permeability": 1e-15, "fracture__tip_load": "faces"},
                                      {"leakoff__model": "coupled", "time__scheme": "bdf2",
                                       "rock__permeability": 1e-15,
                                       "fracture__tip_load": "caps"}])
def test_injection_conserves_the_fluid_mass(leakoff):
    """Coupled: λ_L its default 2 k/(μ b) (8.6e-11 m/(Pa s)); the volumes are booked exactly
    (measured mass balance 1e-14), with BDF2 and the caps' storage (the default tip load) too
    (BDF2's step increments sum to zero), and with the faces' (fracture.tip_load = faces)."""
    result = hfcoupled.run(config.from_dict(plate(**leakoff)), quiet=True)
    ts = result.timeseries
    assert ts.column("time")[-1] == pytest.approx(3e-3, rel=1e-12)
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-3   # issue #4, every step
    injected = ts.column("injected_volume")
    assert injected[-1] == pytest.approx(1e-4 * 3e-3, rel=1e-12, abs=0)
    stored = ts.column("fracture_volume") + ts.column("leaked_volume")
    initial = stored[0]
    assert np.allclose(stored - initial, injected, rtol=1e-3, atol=0)
    assert (ts.column("well_pressure_0")[1:] > 0.5e6).all()   # injection raises the pressure
    assert result.summary["fracture"]["mass_balance_error_max"] < 1e-3
    model = leakoff["leakoff__model"]
    if model == "carter":  # on an unchanged Γ_h: 4 C_L Σ L_i (sqrt(t − t_0,i) − sqrt(−t_0,i))
        assert (ts.column("fracture_length") == ts.column("fracture_length")[0]).all()
        age = leakoff.get("leakoff__initial_crack_age", 0.0)
        gamma = result.problem.gamma
        points, lengths = gamma.gathered(gamma.lumped_mass.array)
        s = np.linalg.norm(points - 1.0, axis=1)  # from the well at the plate's centre
        exposed = age * (1 - (s / s.max()) ** 2)  # −t_0: leakoff.initial_crack_age
        assert exposed.max() == pytest.approx(age) and exposed.min() == 0.0
        t = ts.column("time")[:, None]
        expected = 4e-6 * (lengths * (np.sqrt(t + exposed) - np.sqrt(exposed))).sum(axis=1)
        assert np.allclose(ts.column("leaked_volume"), expected, rtol=1e-10, atol=0)
        if age > 0:  # less than a fresh crack's 4 C_L |Γ_h| sqrt(t): a loss that has slowed
            fresh = 4e-6 * ts.column("fracture_length") * np.sqrt(ts.column("time"))
            assert (ts.column("leaked_volume")[1:] < 0.9 * fresh[1:]).all()
    elif model == "coupled":
        leaked = ts.column("leaked_volume")
        assert (np.diff(leaked) > 0).all() and leaked[-1] > 0.01 * injected[-1]
        assert np.abs(ts.column("mass_balance_error")).max() < 1e-10
    else:
        assert (ts.column("leaked_volume") == 0).all()


def test_pressurised_crack_opens_like_sneddon():
    """Fixed pressure p = 0.3 of the breakdown pressure K_IC/sqrt(π a), no flow, a/ℓ = 10,
    h/ℓ = 1/2: the band opens more than Sneddon's crack, as one a little longer (measured by
    hand: +17 % in volume at a/ℓ = 10, +10 % at 20; benchmarks/sneddon.py); here the
    volume must lie within [1, 1.25] of 2π p a²/E' and the centre opening within [0.95, 1.15]
    of 4 p a/E' — a wrong load or aperture by a factor 2 is far outside."""
    p = 0.3 * 0.52e6 / math.sqrt(math.pi * A)
    table = plate(ell=A / 10, fracture__flow="pressure", fracture__initial_pressure=p)
    del table["wells"]
    table["time"] = {"end": 1.0, "dt": 1.0, "scheme": "backward_euler"}
    result = hfcoupled.run(config.from_dict(table), quiet=True)
    problem = result.problem
    volume = problem.fracture_volume()
    sneddon = 2 * math.pi * p * A**2 / E_PRIME
    assert 1.0 <= volume / sneddon <= 1.25
    points, w = problem.gamma.gathered(problem.flow.aperture.x.array)
    x = points[:, 0] - 1.0
    centre = np.interp(0.0, np.sort(x), w[np.argsort(x)])
    reference = analytical.sneddon_opening(0.0, A, p, E_PRIME)
    assert 0.95 <= centre / reference <= 1.15
    # the band's cap beyond the tips is not read as opening: it was, and the end vertices
    # then opened 2.9 and 3.4 times as much as their neighbours (measured by hand); now 0.7
    # and 1.26 times (the last vertex is the ridge's, a little beyond the drawn tip)
    ends = w[np.argsort(x)]
    assert ends[0] < 1.5 * ends[1] and ends[-1] < 1.5 * ends[-2]


def test_a_crack_stepping_between_rows_of_vertices_opens_like_a_straight_one():
    """A pressurised crack whose line steps sideways by 0.4 ℓ halfway (given as three cracks
    end to end: one chain, one source of Γ_h) opens like the straight crack: the ridge steps
    from one row of vertices to the next there, and before Γ_h was smoothed (fracture.
    smoothing) the vertices of the step opened 1/30 of their neighbours (measured by hand,
    the one-wing KGD mesh: 5e-7 against 1.7e-5 m). Here every vertex opens within 25 % of the
    straight crack's opening at the same x, and the volume within 5 %."""
    p = 0.3 * 0.52e6 / math.sqrt(math.pi * A)
    c, step = 1.0, 0.4 * A / 10

    def pressurised(cracks):
        table = plate(ell=A / 10, fracture__flow="pressure", fracture__initial_pressure=p)
        del table["wells"]
        table["damage"]["initial_cracks"] = [{"start": a, "end": b} for a, b in cracks]
        table["time"] = {"end": 1.0, "dt": 1.0, "scheme": "backward_euler"}
        problem = hfcoupled.run(config.from_dict(table), quiet=True).problem
        points, w = problem.gamma.gathered(problem.flow.aperture.x.array)
        order = np.argsort(points[:, 0])
        return problem.fracture_volume(), points[order, 0], w[order]

    straight = pressurised([([c - A, c], [c + A, c])])
    stepped = pressurised([([c - A, c], [c - step / 2, c]),
                           ([c - step / 2, c], [c + step / 2, c + step]),
                           ([c + step / 2, c + step], [c + A, c + step])])
    assert abs(stepped[0] / straight[0] - 1) < 0.05
    inside = np.abs(stepped[1] - c) < 0.8 * A
    expected = np.interp(stepped[1][inside], straight[1], straight[2])
    assert np.abs(stepped[2][inside] / expected - 1).max() < 0.25


@pytest.fixture(scope="module")
def written_run(tmp_path_factory):
    """A short injection written to disk, with a field output at 1 ms besides t = 0 and the
    end (3 ms); the same directory on every rank."""
    comm = MPI.COMM_WORLD
    base = Path(comm.bcast(str(tmp_path_factory.mktemp("fracture-output")), root=0))
    table = plate(ell=A / 5)
    table["output"] = {"plots": False, "times": [1e-3]}
    return hfcoupled.run(config.from_dict(table), output_dir=base / "out", quiet=True)


def test_fracture_geometry_is_written_with_the_fields(written_run):
    result = written_run
    out = result.output_dir
    index = json.loads((out / "fracture" / "index.json").read_text())
    times = [entry["time_s"] for entry in index["outputs"]]
    assert times == pytest.approx([0.0, 1e-3, 3e-3], abs=1e-12)
    last = json.loads((out / index["outputs"][-1]["file"]).read_text())
    vertices, edges = np.array(last["vertices"]), np.array(last["edges"])
    assert len(last["fracture_pressure"]) == len(last["aperture"]) == len(vertices) \
        == len(last["fluid_volume"]) == len(last["arrival_time"])
    # the vertices' fluid volumes are the fracture's of the timeseries at that time; the
    # initial crack was reached at t = 0 (no leakoff.initial_crack_age), the rest since
    assert sum(last["fluid_volume"]) == pytest.approx(
        result.timeseries.column("fracture_volume")[-1], rel=1e-12)
    first = json.loads((out / index["outputs"][0]["file"]).read_text())
    assert first["arrival_time"] == [0.0] * len(first["vertices"])
    assert 0.0 <= min(last["arrival_time"]) and max(last["arrival_time"]) <= last["time_s"]
    assert edges.max() < len(vertices) and len(last["parent_facets"]) == len(edges)
    lengths = np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)
    assert lengths.sum() == pytest.approx(last["length"], rel=1e-12)
    assert last == {**result.fracture, "time_s": last["time_s"]}


@pytest.mark.serial
def test_fracture_vtu_and_pvd_match_the_json(written_run):
    """Every fracture/NNNN.vtu holds exactly its JSON's Γ_h (both store float64 losslessly),
    fracture.pvd lists them all with their times, and each edge's parent_facet is the bulk
    facet between its two vertices (its midpoint, from the bulk mesh, is the edge's)."""
    out = written_run.output_dir
    outputs = json.loads((out / "fracture" / "index.json").read_text())["outputs"]
    collection = ElementTree.parse(out / "fracture.pvd").getroot()
    assert collection.get("type") == "Collection"
    datasets = [(float(d.get("timestep")), d.get("file")) for d in collection.iter("DataSet")]
    assert datasets == [(entry["time_s"], entry["file"].replace(".json", ".vtu"))
                        for entry in outputs]
    for entry, (_, vtu) in zip(outputs, datasets):
        state = json.loads((out / entry["file"]).read_text())
        mesh = meshio.read(out / vtu)
        vertices = np.array(state["vertices"])
        assert np.array_equal(mesh.points, np.column_stack([vertices, 0 * vertices[:, 0]]))
        assert [block.type for block in mesh.cells] == ["line"]
        assert np.array_equal(mesh.cells[0].data, state["edges"])
        assert sorted(mesh.point_data) == ["aperture", "arrival_time", "fluid_volume",
                                           "fracture_pressure"]
        for name, values in mesh.point_data.items():
            assert np.array_equal(values, state[name]), name
        assert list(mesh.cell_data) == ["parent_facet"]
        assert np.array_equal(mesh.cell_data["parent_facet"][0], state["parent_facets"])

    # the last state's parent facets, located in the bulk mesh by their global numbers
    bulk = written_run.problem.gamma.damage_space.mesh
    facet_map = bulk.topology.index_map(1)
    owned = facet_map.local_to_global(np.arange(facet_map.size_local, dtype=np.int32))
    mine = np.flatnonzero(np.isin(owned, state["parent_facets"])).astype(np.int32)
    bulk.topology.create_connectivity(1, 0)
    found = dict(zip(np.concatenate(MPI.COMM_WORLD.allgather(owned[mine])).tolist(),
                     np.concatenate(MPI.COMM_WORLD.allgather(
                         dmesh.compute_midpoints(bulk, 1, mine)[:, :2]))))
    ridge = np.array(state["ridge_vertices"])
    midpoints = ridge[np.array(state["edges"])].mean(axis=1)
    facet_midpoints = np.array([found[f] for f in state["parent_facets"]])
    assert np.allclose(facet_midpoints, midpoints, rtol=0, atol=1e-12)   # 2 m plate: round-off
    # the flow line: the ridge smoothed along it (σ = ℓ), so within a few h of it
    assert np.abs(vertices - ridge).max() < 2 * written_run.case["damage.length_scale"]


def test_viscous_injection_into_a_closed_crack_keeps_a_smooth_pressure():
    """A 0.1 Pa s fluid injected into a crack opened only by 0.5 MPa: the flow is so slow that
    each vertex's volume is all but fixed, and without the pressure stabilisation of
    hfcoupled/lubrication.py the pressure became a vertex-to-vertex checkerboard (±1 MPa
    after one step, measured by hand) and the Newton failed at the second step. With it,
    every step converges in a few iterations (measured 4 after the first step's 12) and, away
    from the well, no vertex's pressure departs from the mean of its neighbours' by more than
    5 % of the pressure rise at the well (measured 1.2 %; the checkerboard was ~100 %)."""
    table = plate(fluid__viscosity=0.1)
    table["time"] = {"end": 4e-4, "dt": 1e-4, "scheme": "backward_euler"}
    result = hfcoupled.run(config.from_dict(table), quiet=True)
    ts = result.timeseries
    assert ts.column("time")[-1] == pytest.approx(4e-4, rel=1e-12)
    assert len(ts.column("time")) == 5                 # no cut-back
    assert ts.column("newton_iterations")[1:].max() <= 10
    assert np.abs(ts.column("mass_balance_error")).max() < 1e-10
    state = result.fracture
    x = np.array(state["vertices"])[:, 0] - 1.0
    order = np.argsort(x)
    x, p = x[order], np.array(state["fracture_pressure"])[order]
    rise = p.max() - 0.5e6
    assert rise > 0.1e6
    second = np.abs(p[1:-1] - (p[:-2] + p[2:]) / 2)
    away = np.abs(x[1:-1]) > 2.5 * H                   # beyond the well's neighbours
    assert second[away].max() < 0.05 * rise


def test_solver_monitor_splits_the_residual_by_field(capsys):
    """solver.monitor: rank 0 prints one line per iteration of the (u, p_m, p_f) Newton, as
    many as the time series counts, whose field norms make up the whole residual's (so the
    u, p_m and p_f rows partition the monolithic vector) and whose worst vertex is on Γ_h;
    and one per staggered iteration, as many as the time series counts, each step's last
    within damage.tolerance."""
    table = plate(solver__monitor=True)
    result = hfcoupled.run(config.from_dict(table), quiet=False)
    printed = capsys.readouterr().out
    if MPI.COMM_WORLD.rank != 0:
        assert printed == ""
        return
    pattern = re.compile(
        r"^    Newton +(\d+): \|R\| (\S+) \(u (\S+), p_m (\S+), p_f (\S+)\); largest p_f "
        r"residual at \((\S+), (\S+)\) m, w (\S+) m, p_f (\S+) Pa; w < 0 at (\d+) vertices; "
        r"p_f changed by (\S+) Pa at most$")
    lines = [pattern.match(line) for line in printed.splitlines()
             if line.startswith("    Newton")]
    assert lines and all(lines)
    ts = result.timeseries
    assert (ts.column("cutbacks") == 0).all()
    iterations = [int(m[1]) for m in lines]
    assert sum(1 for i in iterations if i > 0) == ts.column("newton_iterations")[1:].sum()
    assert iterations.count(0) >= len(ts.column("time")) - 1   # a solve or more per step
    for m in lines:
        total, u, p_m, p_f = (float(m[k]) for k in range(2, 6))
        assert math.hypot(u, p_m, p_f) == pytest.approx(total, rel=2e-3)  # 4 digits each
        if int(m[1]) == 0:
            assert float(m[11]) == 0.0
    staggered = [float(m[1]) for m in re.finditer(
        r"^  staggered +\d+: max \|Δd\| (\S+) \(tolerance", printed, re.MULTILINE)]
    assert len(staggered) == ts.column("staggered_iterations").sum() > 0
    ends = np.cumsum(ts.column("staggered_iterations")).astype(int) - 1
    assert all(staggered[k] <= 1e-4 for k in ends)   # damage.tolerance's default
    points = np.array(result.fracture["vertices"])
    for m in lines:
        where = np.array([float(m[6]), float(m[7])])
        # on Γ_h: printed to 0.1 mm, and its vertices move a little between steps (smoothing)
        assert np.linalg.norm(points - where, axis=1).min() < 0.1 * H


def test_a_grown_fracture_is_broken_through_behind_its_tips():
    """With fracture.broken_core = h (default 0), Γ_h grown by a band whose ridge alone is
    broken (d = 1 on the line, the optimal profile across it) gets the cored profile of the
    initial cracks behind its tips (d = 1 within the core), on its edges farther than core + ℓ
    from the tips: the last ℓ/2 before a tip keeps its damage, so the coring cannot move a
    tip; a failed step's reset undoes it."""
    table = plate(fracture__broken_core=H)
    table["domain"]["refinements"][0]["embed"] = True  # vertices all along the line
    problem, field = simulation.build_problem(config.from_dict(table))
    hfcoupled.coupling.staggered(problem, field, problem.apply_load, 1e-4, 200)
    problem.commit_step()
    c = 1.0
    field.add_cracks([((c - 2 * A, c), (c + 2 * A, c))])  # the grown band, without a core
    assert problem.update_fracture()
    tips = problem.gamma.network.points[:, 0]
    assert tips.max() == pytest.approx(c + 2 * A, abs=H) and tips.min() == pytest.approx(
        c - 2 * A, abs=H)
    before = field.d.x.array.copy()
    core, margin = problem.core, problem.core_margin
    assert core == pytest.approx(H) and margin == pytest.approx(H + ELL)
    field.break_along(problem.broken_segments(), core)
    x = field.space.tabulate_dof_coordinates()
    owned = field.space.dofmap.index_map.size_local
    near = (np.abs(x[:owned, 1] - c) < 0.9 * core) & (np.abs(x[:owned, 1] - c) > 0.1 * core)
    behind = near & (np.abs(x[:owned, 0] - c) > A + 2 * H) & (
        np.abs(x[:owned, 0] - c) < 2 * A - margin - H)
    at_tip = near & (np.abs(x[:owned, 0] - c) > 2 * A - ELL / 2)  # the cored profile's
    # reach beyond the last cored edge (margin − core = ℓ from the tip) stops short of these
    comm = problem.comm
    count = lambda mask: comm.allreduce(int(mask.sum()), op=MPI.SUM)
    assert count(behind) > 10 and count(at_tip) > 2
    assert count(behind & (before[:owned] < 0.9)) > 5          # partly intact before
    assert count(behind & (field.d.x.array[:owned] < 1.0)) == 0  # broken through after
    assert count(at_tip & (field.d.x.array[:owned] != before[:owned])) == 0
    assert np.all(field.lower.x.array >= field.d.x.array - 1e-15)
    field.reset()
    assert np.array_equal(field.d.x.array, before)
    assert np.array_equal(field.lower.x.array, before)


@pytest.mark.serial
def test_mumps_short_of_workspace_is_given_more():
    """A matrix whose tiny diagonal forces MUMPS to delay pivots past its analysis's estimate
    (INFOG(1) = −9 at the default ICNTL(14) = 20 %, as a KGD M-vertex trial's Jacobian did):
    coupling.larger_mumps_workspace doubles ICNTL(14), a new solver with it (as
    HydraulicFracture makes one, from the options database) solves again, until the
    factorisation fits (here at 80 %); other outcomes and solvers get None."""
    import scipy.sparse as sp
    from petsc4py import PETSc

    n = 60
    ring = sp.diags([np.ones(n - 1), np.ones(n - 1)], [-1, 1])
    a = sp.csr_matrix(-sp.kron(sp.eye(n), ring) - sp.kron(ring, sp.eye(n))
                      + 1e-10 * sp.eye(n * n))
    matrix = PETSc.Mat().createAIJ(size=a.shape, csr=(a.indptr, a.indices, a.data),
                                   comm=MPI.COMM_SELF)
    matrix.assemble()
    b, x = matrix.createVecs()
    b.set(1.0)
    options, prefix = PETSc.Options(), "workspace_test_"

    def solved(relaxation):
        if relaxation is not None:
            options[f"{prefix}mat_mumps_icntl_14"] = relaxation
        ksp = PETSc.KSP().create(MPI.COMM_SELF)
        ksp.setOptionsPrefix(prefix)
        ksp.setOperators(matrix)
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType("mumps")
        ksp.setFromOptions()
        ksp.solve(b, x)
        return ksp

    relaxations = [None]
    try:
        for _ in range(10):
            ksp = solved(relaxations[-1])
            relaxations.append(coupling.larger_mumps_workspace(ksp))
            if relaxations[-1] is None:
                break
    finally:
        options.delValue(f"{prefix}mat_mumps_icntl_14")
    assert relaxations[1] == 40 and relaxations[-1] is None  # the default 20 % fails
    assert ksp.getConvergedReason() > 0
    assert ksp.getPC().getFactorMatrix().getMumpsIcntl(14) == relaxations[-2]
    residual = b.duplicate()
    matrix.mult(x, residual)
    residual.axpy(-1.0, b)
    assert residual.norm() < 1e-8 * b.norm()
    ksp.getPC().setType("jacobi")
    assert coupling.larger_mumps_workspace(ksp) is None


@pytest.mark.serial
def test_a_failed_factorisation_does_not_fail_the_next_solves():
    """PETSc skips the numeric factorisation of a MUMPS factor whose last one failed, so a
    Newton solver whose LU failed once (a singular Jacobian) fails every later solve, those of
    a cut-back step included (MUMPS error −3: no factorisation; an M-vertex trial's step so
    failed at every Δt). damage.forget_failed_factorisation, which the monolithic, Biot and
    damage solves call on a failed linear solve, drops the factor: the next solve, from a
    start where the Jacobian is regular, converges, where without it it fails."""
    from petsc4py import PETSc

    from hfcoupled.damage import forget_failed_factorisation

    def residual(snes, x, f):  # x² − 1 = 0: J = diag(2x), singular at x = 0
        f.setArray(x.getArray(readonly=True) ** 2 - 1.0)

    def jacobian(snes, x, matrix, preconditioner):
        for i, value in enumerate(x.getArray(readonly=True)):
            matrix.setValue(i, i, 2.0 * value)
        matrix.assemble()

    def second_solve(forget: bool):
        matrix = PETSc.Mat().createAIJ((4, 4), nnz=1, comm=MPI.COMM_SELF)
        matrix.setUp()
        snes = PETSc.SNES().create(MPI.COMM_SELF)
        f = matrix.createVecLeft()
        snes.setFunction(residual, f)
        snes.setJacobian(jacobian, matrix, matrix)
        snes.getKSP().setType("preonly")
        snes.getKSP().getPC().setType("lu")
        snes.getKSP().getPC().setFactorSolverType("mumps")
        x = f.duplicate()
        x.set(0.0)
        snes.solve(None, x)
        assert snes.getConvergedReason() == PETSc.SNES.ConvergedReason.DIVERGED_LINEAR_SOLVE
        if forget:
            assert forget_failed_factorisation(snes.getKSP()) == -10  # numerically singular
            assert forget_failed_factorisation(snes.getKSP()) is None  # nothing left to drop
        x.set(0.5)
        try:
            snes.solve(None, x)
        except PETSc.Error:
            return None
        return snes.getConvergedReason(), x.getArray().copy()

    assert second_solve(forget=False) is None
    reason, solution = second_solve(forget=True)
    assert reason > 0
    assert np.allclose(solution, 1.0, rtol=1e-10)
