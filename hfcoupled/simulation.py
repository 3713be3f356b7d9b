"""A run: build the problem from a case, step it in time, write results.

``run(case)`` is the Python API behind ``hfcoupled run``. It validates everything (case keys,
benchmark assumptions, the output directory) before the first solve, prints one progress line
per step on rank 0, cuts the step back when a solve fails, and writes the output directory
described in :mod:`hfcoupled.io` only when the run has finished, keeping a checkpoint to
restart from (:mod:`hfcoupled.checkpoint`; ``run(..., restart=True)``).
"""

from __future__ import annotations

import math
import time as _time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mpi4py import MPI

from dolfinx import fem

from . import __version__, checkpoint, config, coupling, damage, heterogeneity, meshing
from . import natural_fractures, nonlocal_damage, verification
from .io import OutputDirectory, OutputError, Table
from .lubrication import Fluid, Leakoff
from .wells import Well
from .metrics import PointSampler, gather_p1, line_points
from .poroelasticity import BiotRock, Poroelasticity, SideCondition

MAX_CUTBACKS = 8         # halvings of a step whose solve fails
MAX_GROWTH_CUTBACKS = 64  # halvings for the crack-growth cap (bounded by time.dt_min anyway)
# Below this diffusion number c·Δt/h² of the first drained step, the Galerkin pressure overshoots
# next to a drained boundary (the discrete maximum principle of consistent-mass P1 diffusion,
# Δt ≥ h²/(6c)); measured in benchmarks/early_time_oscillation.py.
MIN_DIFFUSION_NUMBER = 1 / 6


class SimulationError(RuntimeError):
    """The run could not continue (e.g. the solver failed even after cutting the step back)."""


@dataclass
class Result:
    """What a run produced: the case, per-step table, summary and the final problem state."""

    case: config.Case
    timeseries: Table
    summary: dict
    problem: Poroelasticity
    output_dir: Path | None = None
    profiles: dict[str, Table] = field(default_factory=dict)
    fracture: dict | None = None  # Γ_h, p_f and w at the end (fluid-driven fractures)


def insitu_stress(case: config.Case) -> np.ndarray:
    """Total in-situ stress tensor σ_0 (Pa, tension positive) from the compressive magnitudes."""
    along_x = case["insitu.s_hmax_direction"] == "x"
    sx, sy = ((case["insitu.s_hmax"], case["insitu.s_hmin"]) if along_x
              else (case["insitu.s_hmin"], case["insitu.s_hmax"]))
    return -np.diag([sx, sy])


#: heterogeneous property → (case key of its nominal value, output name, unit)
PROPERTIES = {"G_c": ("rock.critical_energy_release_rate", "critical_energy_release_rate",
                      "J/m^2"),
              "T": ("rock.tensile_strength", "tensile_strength", "Pa"),
              "E": ("rock.young_modulus", "young_modulus", "Pa")}


def property_multipliers(case: config.Case, mesh) -> dict:
    """The Weibull multiplier λ (DG0, mean 1) of each property in heterogeneity.fields.

    The i-th name of config.HETEROGENEOUS_FIELDS (G_c, T, E) is drawn with the seed
    heterogeneity.seed + i: the fields are independent of each other, and each is fixed by the
    seed whatever the other fields chosen and whatever the number of ranks.
    """
    return {name: heterogeneity.weibull_multipliers(
        mesh, case["heterogeneity.weibull_shape"], case["heterogeneity.seed"] + offset,
        case["heterogeneity.correlation_length"])
        for offset, name in enumerate(config.HETEROGENEOUS_FIELDS)
        if name in case["heterogeneity.fields"]}


def damage_properties(case: config.Case, multipliers: dict, weak_bands=None):
    """G_c (J/m²) and ℓ (m) of the damage energy: numbers, or DG0 fields when heterogeneous.

    Heterogeneous G_c, T or E keep the strength relation cell by cell: ℓ ∝ G_c E / T², i.e.
    ℓ = ℓ_0 λ_Gc λ_E / λ_T², with ℓ_0 = damage.length_scale, unless ℓ was given explicitly
    (then the AT1 strength sqrt(3 G_c E'/(8 ℓ)) varies as sqrt(λ_Gc λ_E)). ``weak_bands``
    (DG0, :func:`hfcoupled.natural_fractures.toughness_multiplier`, or None) multiplies G_c
    only: ℓ stays, so the weak bands' strength is sqrt(factor) times the rock's.
    """
    gc, ell = case["rock.critical_energy_release_rate"], case["damage.length_scale"]
    if not multipliers and weak_bands is None:
        return gc, ell
    space = next(iter(multipliers.values())).function_space if multipliers else \
        weak_bands.function_space
    lam = {name: multipliers[name].x.array if name in multipliers else 1.0
           for name in config.HETEROGENEOUS_FIELDS}
    gc_field = fem.Function(space, name="critical_energy_release_rate")
    gc_field.x.array[:] = gc * lam["G_c"] * (1.0 if weak_bands is None else weak_bands.x.array)
    if "damage.length_scale" in case.explicit or not multipliers:
        return gc_field, ell
    ell_field = fem.Function(space, name="length_scale")
    ell_field.x.array[:] = ell * lam["G_c"] * lam["E"] / lam["T"] ** 2
    return gc_field, ell_field


def build_problem(case: config.Case, comm: MPI.Comm = MPI.COMM_WORLD):
    """The Biot problem of a case and, with damage, its damage field (else None)."""
    problem, field, _, _ = _build(case, comm)
    return problem, field


def _build(case: config.Case, comm: MPI.Comm):
    """:func:`build_problem`, the property multipliers (:func:`property_multipliers`) and the
    weak bands' G_c factor (:func:`hfcoupled.natural_fractures.toughness_multiplier`)."""
    refinements = tuple(meshing.Refinement(tuple(r["start"]), tuple(r["end"]),
                                           r["mesh_size"], r["width"])
                        for r in case["domain.refinements"])
    cracks = [(tuple(c["start"]), tuple(c["end"])) for c in case["damage.initial_cracks"]]
    flaws = natural_fractures.from_case(case)
    embedded = cracks + [segment for flaw in flaws for segment in flaw.segments] + [
        (tuple(r["start"]), tuple(r["end"])) for r in case["domain.refinements"]
        if r.get("embed", False)]
    domain = meshing.rectangle(comm, case["domain.width"], case["domain.height"],
                               case["domain.mesh_size"], case["domain.structured"], refinements,
                               () if case["domain.structured"] else tuple(embedded))
    multipliers = property_multipliers(case, domain.mesh)
    weak_bands = natural_fractures.toughness_multiplier(
        domain.mesh, flaws, natural_fractures.band_half_width(case["damage.length_scale"]))
    r = case.rock
    rock = BiotRock(r.young_modulus, r.poisson_ratio, r.biot_coefficient, r.biot_modulus,
                    r.permeability, case["fluid.viscosity"])
    sides = {side: SideCondition(**{k: case[f"boundary.{side}.{k}"] for k in (
        "mechanical", "normal_stress", "normal_stress_rate", "shear_stress", "force",
        "displacement_rate", "hydraulic", "pressure")}) for side in config.SIDES}
    model = None
    if case["damage.model"] != "none":
        gc, ell = damage_properties(case, multipliers, weak_bands)
        model = damage.DamageModel(
            model=case["damage.functional"], energy_release_rate=gc, length_scale=ell,
            residual_stiffness=case["damage.residual_stiffness"], split=case["damage.split"],
            compression_factor=damage.compression_factor(
                r.poisson_ratio, case["rock.compressive_strength"] / r.tensile_strength))
    field = damage.DamageField(domain.mesh) if model else None
    if case["damage.model"] == "nonlocal":
        field = nonlocal_damage.NonlocalDamageField(domain.mesh, case["damage.kernel"],
                                                    case["damage.horizon"])
    common = dict(
        initial_pore_pressure=case["insitu.pore_pressure"],
        scheme=case["time.scheme"], linear_solver=case["solver.linear"],
        rtol=case["solver.rtol"], max_iterations=case["solver.max_iterations"],
        newton_max_iterations=case["solver.newton_max_iterations"],
        split_active_set=case["solver.split_active_set"],
        insitu_stress=insitu_stress(case), damage_model=model,
        damage=field.d if field else None, young_modulus_multiplier=multipliers.get("E"))
    if case["fracture.flow"] != "none":
        well_list = wells(case)
        problem = coupling.HydraulicFracture(
            domain, rock, sides, fluid=fluid(case), leakoff=Leakoff(
                case["leakoff.model"], case["leakoff.carter_coefficient"],
                case["leakoff.coefficient"]),
            wells=well_list, min_aperture=case["fracture.min_aperture"],
            ridge_threshold=case["fracture.ridge_threshold"], reach=case["fracture.reach"],
            tip_radius=2 * case["damage.length_scale"], smoothing=case["fracture.smoothing"],
            tip_load=case["fracture.tip_load"],
            initial_age=case["leakoff.initial_crack_age"],
            core=case["fracture.broken_core"],
            core_margin=case["fracture.broken_core"] + case["damage.length_scale"],
            initial_fracture_pressure=case["fracture.initial_pressure"],
            initial_pressure_profile=case["fracture.initial_pressure_profile"],
            pressure_stabilization=case["fracture.pressure_stabilization"]
            * case["damage.length_scale"] * (1 - rock.poisson_ratio**2) / rock.young_modulus,
            fixed_pressure=case["fracture.flow"] == "pressure",
            fracture_linear_solver=case["solver.fracture_linear"],
            seeds=_crack_seeds(cracks, [w.position for w in well_list]), **common)
    else:
        problem = Poroelasticity(domain, rock, sides,
                                 crack_pressure=case["damage.crack_pressure"],
                                 crack_pressure_rate=case["damage.crack_pressure_rate"],
                                 **common)
    if model:
        field.setup(model, problem.driving_energy(), case["damage.linear_solver"],
                    load_energy=problem.damage_load_energy())
        field.add_cracks(cracks, case["damage.initial_crack_core"])
        for flaw in flaws:
            if flaw.seed == "damage":
                field.add_cracks(flaw.segments, 0.0, flaw.damage)
    return problem, field, multipliers, weak_bands


def _crack_seeds(cracks, well_positions) -> list[tuple[float, float]]:
    """Sources (m) of Γ_h besides the wells: one per chain of initial cracks (cracks joined
    end to end, such as a polyline given segment by segment) that no well lies on, the
    midpoint of its first crack, so that a crack without a well is part of Γ_h too. (A source
    on a chain beside its well would cut the well off Γ_h where the well is at the chain's
    end, as in a one-wing KGD model: the paths from the tip would end at the nearer source;
    and two sources on one chain make a false tip between them, where the distance from the
    nearer source peaks.)"""
    points = np.asarray(well_positions, float).reshape(-1, 2)
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    ends = np.asarray(cracks, float).reshape(-1, 2, 2)  # (crack, end, xy)
    touching = np.linalg.norm(ends[:, None, :, None] - ends[None, :, None, :], axis=-1)
    joined = csr_matrix(touching.reshape(len(ends), len(ends), 4).min(axis=2) < 1e-9)
    _, chain = connected_components(joined, directed=False)
    with_well = {chain[i] for i, (a, b) in enumerate(cracks) if len(points) and
                 natural_fractures.distance_to_segments(points, [(a, b)]).min() <= 1e-9}
    first = {}  # each chain without a well: its first crack
    for i, c in enumerate(chain):
        if c not in with_well:
            first.setdefault(c, i)
    return [tuple((np.add(*cracks[i]) / 2).tolist()) for i in sorted(first.values())]


def fluid(case: config.Case) -> Fluid:
    return Fluid(case["fluid.rheology"], case["fluid.viscosity"],
                 case["fluid.power_law_index"], case["fluid.consistency"])


def wells(case: config.Case) -> list[Well]:
    return [Well(tuple(w["position"]), float(w.get("rate", 0.0)),
                 tuple(tuple(float(x) for x in e) for e in w.get("schedule", [])))
            for w in case["wells"]]


def run(case: config.Case | str | Path, output_dir: str | Path | None = None,
        overwrite: bool = False, quiet: bool = False,
        comm: MPI.Comm = MPI.COMM_WORLD, restart: bool = False) -> Result:
    """Run a case (a :class:`~hfcoupled.config.Case` or a TOML path).

    With ``output_dir`` None nothing is written; the :class:`Result` holds the time series,
    the summary and the final fields. With ``restart`` the run in ``output_dir`` is continued
    from its checkpoint (:mod:`hfcoupled.checkpoint`; an unfinished run's, else a finished
    one's, to carry it on to a later ``time.end``), on any number of ranks; the case may
    differ from the checkpoint's only in :data:`hfcoupled.config.RESTART_MUTABLE`.
    """
    if not isinstance(case, config.Case):
        case = config.load(case)
    started = _time.perf_counter()
    resumed = _read_checkpoint(case, output_dir, comm) if restart else None
    problem, field, multipliers, weak_bands = _build(case, comm)
    check = verification.for_case(case, problem, field)  # may raise CaseError: nothing written yet
    if resumed is not None:  # a mesh that is not the checkpoint's fails here, still unwritten
        if field is not None:
            field.restore_checkpoint(resumed["damage"])
        problem.restore_checkpoint(resumed["problem"])
    output = OutputDirectory(output_dir, comm, overwrite, resume=restart) \
        if output_dir is not None else None
    try:
        result = _time_loop(case, problem, field, multipliers, weak_bands, check, output,
                            quiet, started, resumed)
    except BaseException as error:
        if output is not None:
            output.fail(f"{type(error).__name__}: {error}")
        raise
    if output is not None:
        result.output_dir = output.commit()
    return result


def _read_checkpoint(case: config.Case, output_dir, comm: MPI.Comm) -> dict:
    """The checkpoint to restart ``output_dir`` from, checked against ``case``."""
    if output_dir is None:
        raise OutputError("a restart needs the output directory of the run to continue")
    path = OutputDirectory.resume_from(output_dir, comm)
    stored = checkpoint.read(path)
    try:
        written = config.from_dict(tomllib.loads(stored["case"]))
    except config.CaseError as error:
        raise checkpoint.CheckpointError(f"the case of checkpoint {path} is not valid with "
                                         f"this hfcoupled: {error}") from None
    changed = config.restart_changes(written, case)
    if changed:
        raise config.CaseError(
            f"restart from {path}: the case differs from the checkpoint's in keys a restart "
            f"may not change: {'; '.join(changed)} (allowed to change: "
            f"{', '.join(config.RESTART_MUTABLE)})")
    t = stored["loop"]["time"]
    if case["time.end"] < t * (1 - 1e-12):
        raise config.CaseError(f"restart from {path}: time.end = {case['time.end']:g} s is "
                               f"before the checkpoint's time, {t:g} s")
    return stored


def _time_loop(case, problem, field, multipliers, weak_bands, check, output, quiet,
               started, resumed=None) -> Result:
    comm = problem.comm
    say = (lambda text: None) if quiet or comm.rank != 0 else (
        lambda text: print(text, flush=True))
    columns = [("step", "-"), ("time", "s"), ("dt", "s"), ("newton_iterations", "-"),
               ("linear_iterations", "-"), ("solves", "-"), ("cutbacks", "-"),
               ("pore_pressure_max", "Pa"), ("pore_pressure_min", "Pa")]
    if problem.plate_side is not None:
        columns += [("plate_displacement", "m"), ("plate_force", "N/m")]
    displaced = [s for s, c in problem.sides.items() if c.mechanical == "displacement"]
    for side in displaced:
        columns += [(f"displacement_{side}", "m"), (f"force_{side}", "N/m")]
    loaded = [s for s, c in problem.sides.items() if c.mechanical == "traction"]
    columns += [(f"normal_stress_{side}", "Pa") for side in loaded]
    hydraulic = isinstance(problem, coupling.HydraulicFracture)
    if hydraulic and case["solver.monitor"] and not quiet:  # (collective: every rank)
        problem.solver_monitor = say
    uniform_crack_pressure = problem.has_crack_pressure and not hydraulic
    if uniform_crack_pressure:
        columns.append(("crack_pressure", "Pa"))
    if problem.tension is not None:
        columns.append(("split_frozen_cells", "-"))
    if field is not None:
        columns += [("staggered_iterations", "-"), ("damage_iterations", "-"),
                    ("damage_max", "-"), ("crack_length", "m"), ("dissipated_energy", "J/m")]
    if hydraulic:
        columns += [("fracture_length", "m"), ("lubrication_vertices", "-")]
        for i in range(len(problem.wells)):
            columns += [(f"well_pressure_{i}", "Pa"), (f"well_aperture_{i}", "m"),
                        (f"well_rate_{i}", "m^2/s")]
        columns += [("injected_volume", "m^2"), ("fracture_volume", "m^2"),
                    ("leaked_volume", "m^2"), ("mass_balance_error", "-")]
    columns += check.columns
    table = Table(columns)
    restarts = 0 if resumed is None else resumed["restarts"] + 1
    fields = _FieldWriter(problem, field, output, restarts)
    fracture_files = _FractureWriter(problem, output)
    _write_properties(case, field, multipliers, weak_bands, output)
    profiles = _Profiles(case, problem, output)
    if output is not None:
        output.write_text("case.toml", case.to_toml())

    end = case["time.end"]
    landings = sorted({float(t) for t in case["output.times"] + check.required_times()} | {end})
    output_times = set(float(t) for t in case["output.times"]) | {end}
    say(f"hfcoupled {__version__}: {case['case.name']} — {problem.num_dofs} dofs on "
        f"{comm.size} rank(s), {case['time.scheme']}, {case['solver.linear']}")
    diffusion_number = _first_step_diffusion_number(case, problem)
    drained = any(c.hydraulic == "drained" for c in problem.sides.values())
    if drained and 0 < diffusion_number < MIN_DIFFUSION_NUMBER:
        say(f"warning: the first step has c·Δt/h² = {diffusion_number:.3g} < "
            f"{MIN_DIFFUSION_NUMBER:.3g}: expect pore-pressure excursions beyond the undrained "
            f"value next to drained boundaries (see docs/validation.md); a first Δt of "
            f"{MIN_DIFFUSION_NUMBER * case['time.dt'] / diffusion_number:.3g} s avoids them")

    def record(step, t, dt, report, cutbacks):
        p = problem.pore_pressure()
        owned = problem.Q.dofmap.index_map.size_local
        row = {"step": step, "time": t, "dt": dt, "newton_iterations": report.newton_iterations,
               "linear_iterations": report.linear_iterations,
               "solves": report.solves, "cutbacks": cutbacks,
               "pore_pressure_max": comm.allreduce(p.x.array[:owned].max(), op=MPI.MAX),
               "pore_pressure_min": comm.allreduce(p.x.array[:owned].min(), op=MPI.MIN)}
        if problem.plate_side is not None:
            row["plate_displacement"] = problem.plate_displacement
            row["plate_force"] = problem.plate_force()
        for side in displaced:
            row[f"displacement_{side}"] = problem.sides[side].displacement_rate * t
            row[f"force_{side}"] = problem.normal_force(side)
        for side in loaded:
            cond = problem.sides[side]
            row[f"normal_stress_{side}"] = cond.normal_stress + cond.normal_stress_rate * t
        if uniform_crack_pressure:
            row["crack_pressure"] = problem.crack_pressure_value
        if problem.tension is not None:
            row["split_frozen_cells"] = report.frozen_cells
        if field is not None:
            row.update(staggered_iterations=report.staggered_iterations,
                       damage_iterations=report.damage_iterations,
                       damage_max=field.max_damage(), crack_length=field.crack_length(),
                       dissipated_energy=field.dissipated_energy())
        if hydraulic:
            row.update(fracture_length=problem.gamma.length,
                       lubrication_vertices=problem.gamma.num_global,
                       injected_volume=problem.injected_volume,
                       fracture_volume=problem.fracture_volume(),
                       leaked_volume=problem.leaked_volume,
                       mass_balance_error=problem.mass_balance_error())
            for i, (pressure, aperture) in enumerate(problem.well_values()):
                row[f"well_pressure_{i}"] = pressure
                row[f"well_aperture_{i}"] = aperture
                row[f"well_rate_{i}"] = problem.wells[i].rate_at(t)
        row.update(check.record(t, problem))
        table.append(row)
        if output is not None:
            output.write_text("timeseries.csv", table.to_csv())
        say(f"step {step:4d}  t = {t:11.4e} s  dt = {dt:10.3e} s  Newton "
            f"{report.newton_iterations:2d}  KSP {report.linear_iterations:4d}"
            f"  p_m max = {row['pore_pressure_max']:11.4e} Pa" + (
                f"  stag {report.staggered_iterations:3d}  d max {row['damage_max']:.3f}"
                f"  crack {row['crack_length']:.4g} m" if field is not None else "") + (
                f"  fracture {row['fracture_length']:.4g} m" if hydraulic else "") + (
                f"  p_well {row['well_pressure_0']:.4e} Pa  mass "
                f"{row['mass_balance_error']:+.1e}" if hydraulic and problem.wells else ""))

    stop_length = case["damage.stop_crack_length"]

    def solve(call, max_growth=0.0):
        return coupling.staggered(problem, field, call, case["damage.tolerance"],
                                  case["damage.max_iterations"], stop_length, max_growth,
                                  case["damage.acceleration_depth"],
                                  case["damage.relaxation"], problem.solver_monitor
                                  if hydraulic else None,
                                  case["damage.staggering"] == "one_pass")

    def reached_stop(report) -> bool:
        return report.stopped or (stop_length > 0 and table.column("crack_length")[-1]
                                  > stop_length)

    def save_checkpoint():
        """checkpoint.pkl: the problem's state and the loop's (collective)."""
        if output is None:
            return
        data = {"case": case.given_toml(), "ranks": comm.size, "restarts": restarts,
                "loop": {"time": t, "step": step, "nominal": nominal, "previous": previous,
                         "total_iterations": total_iterations, "columns": table.columns,
                         "rows": table.rows, "fracture_index": fracture_files.index,
                         "profiles": {n: p.rows for n, p in profiles.tables.items()},
                         "verification": check.state(),
                         "wall_time": elapsed + _time.perf_counter() - started},
                "problem": problem.checkpoint_state(),
                "damage": field.checkpoint_state() if field is not None else None}
        target = output.path(checkpoint.FILE_NAME)  # collective
        error = None
        if comm.rank == 0:
            try:
                checkpoint.write(target, data)
            except OSError as err:  # the previous checkpoint is kept (atomic write)
                error = f"cannot write the checkpoint {target}: {err}"
        error = comm.bcast(error, root=0)
        if error:
            raise OutputError(error)

    if resumed is None:
        try:  # the initial load has no time step to cut back
            report = solve(problem.apply_load)
            if not np.all(np.isfinite(problem.state.x.array)):
                raise FloatingPointError("non-finite values in the solution")
        except (RuntimeError, FloatingPointError) as error:
            raise SimulationError(f"the initial state (step 0, t = 0 s: the in-situ stress, "
                                  f"the initial cracks' pressure and the loads at t = 0, "
                                  f"applied at once) failed: {error}") from error
        problem.commit_step()
        record(0, 0.0, 0.0, report, 0)
        t, step, nominal, previous, elapsed = 0.0, 0, case["time.dt"], None, 0.0
        total_iterations = report.linear_iterations
        stopped = reached_stop(report) if field is not None else False
    else:
        loop = resumed["loop"]
        if [tuple(c) for c in loop["columns"]] != table.columns:
            raise checkpoint.CheckpointError("the checkpoint's time series has other columns "
                                             "than this case's")
        t, step, nominal, previous = loop["time"], loop["step"], loop["nominal"], \
            loop["previous"]
        total_iterations, elapsed = loop["total_iterations"], loop["wall_time"]
        table.rows = [list(row) for row in loop["rows"]]
        for name, rows in loop["profiles"].items():
            profiles.tables[name].rows = [list(row) for row in rows]
        fracture_files.index = list(loop["fracture_index"])
        check.set_state(loop["verification"])
        # a run that stopped at damage.stop_crack_length stays stopped (unless it was raised)
        stopped = field is not None and stop_length > 0 and \
            table.column("crack_length")[-1] > stop_length
        say(f"restart {restarts}: from the checkpoint of step {step}, t = {t:.6g} s")
    fields.write(t)   # a restart's field files start at its time
    if resumed is None:
        fracture_files.write(0.0)
        profiles.write(0.0)
    save_checkpoint()

    growth, dt_max, dt_min = case["time.dt_growth"], case["time.dt_max"], case["time.dt_min"]
    while t < end * (1 - 1e-12) and not stopped:
        target = next(x for x in landings if x > t * (1 + 1e-12))
        dt = min(nominal, dt_max)
        if case["time.scheme"] == "bdf2" and previous is not None:
            dt = min(dt, 2.0 * previous)  # variable-step BDF2 is zero-stable for ratios < 2.41
        remaining = target - t
        if math.ceil(remaining / dt - 1e-9) <= 2:
            dt = remaining / math.ceil(remaining / dt - 1e-9)
        snapshot = problem.snapshot()
        failures = 0
        for cutbacks in range(MAX_CUTBACKS + 1 + MAX_GROWTH_CUTBACKS):
            try:
                capped = case["damage.max_crack_growth"] if dt > dt_min * (1 + 1e-9) else 0.0
                report = solve(lambda: problem.step(dt), capped)
                if not np.all(np.isfinite(problem.state.x.array)):
                    raise FloatingPointError("non-finite values in the solution")
                break
            except coupling.CrackGrowthExceeded as error:
                problem.restore(snapshot)
                field.reset()
                say(f"  {error}; cutting dt from {dt:.3e} s to {max(dt / 2, dt_min):.3e} s")
                dt = max(dt / 2, dt_min)
            except (RuntimeError, FloatingPointError) as error:
                failures += 1
                if failures > MAX_CUTBACKS:
                    raise SimulationError(f"step {step + 1} at t = {t:.6g} s failed after "
                                          f"{MAX_CUTBACKS} cut-backs: {error}") from error
                problem.restore(snapshot)
                if field is not None:
                    field.reset()
                say(f"  step failed ({error}); cutting dt from {dt:.3e} s to {dt / 2:.3e} s")
                dt /= 2
        problem.commit_step()
        t = target if math.isclose(t + dt, target, rel_tol=1e-12) else t + dt
        step += 1
        previous = dt
        if cutbacks:
            nominal = dt
        elif dt >= nominal * (1 - 1e-12):
            nominal *= growth
        total_iterations += report.linear_iterations
        record(step, t, dt, report, cutbacks)
        stopped = field is not None and reached_stop(report)
        if stopped:
            say(f"stop: the crack length {table.column('crack_length')[-1]:.4g} m exceeds "
                f"damage.stop_crack_length = {stop_length:g} m"
                + (" (within the staggered iterations of this step)" if report.stopped else ""))
        every = case["output.fields_every"]
        written = stopped or any(math.isclose(t, x, rel_tol=1e-12) for x in output_times) or (
            every and step % every == 0)
        if written:
            fields.write(t)
            fracture_files.write(t)
            profiles.write(t)
        checkpoints = case["output.checkpoint_every"]
        if written or (checkpoints and step % checkpoints == 0):
            save_checkpoint()

    fields.close()
    wall = comm.allreduce(elapsed + _time.perf_counter() - started, op=MPI.MAX)
    summary = {"case": case["case.name"], "hfcoupled_version": __version__,
               "ranks": comm.size, "dofs": problem.num_dofs,
               "cells": problem.domain.mesh.topology.index_map(2).size_global,
               "mesh_size_m": case["domain.mesh_size"], "steps": step, "final_time_s": t,
               "restarts": restarts,
               "first_step_diffusion_number": diffusion_number,
               "linear_iterations_total": total_iterations, "wall_time_s": wall,
               "stopped_at_crack_length": stopped,
               "pore_pressure_max_Pa": table.column("pore_pressure_max")[-1]}
    if problem.plate_side is not None:
        summary["plate_displacement_m"] = problem.plate_displacement
    if multipliers:
        summary["heterogeneity"] = _heterogeneity_summary(case, multipliers)
    if field is not None:
        summary["damage"] = _damage_summary(case, field, table)
    if case["natural_fractures"]:
        summary["natural_fractures"] = natural_fractures.summary(
            natural_fractures.from_case(case),
            natural_fractures.band_half_width(case["damage.length_scale"]), weak_bands)
    if hydraulic:
        errors = np.abs(table.column("mass_balance_error"))
        summary["fracture"] = {
            "fluid": case["fluid.rheology"], "fluid_modulus_Pa_s^n": problem.fluid.modulus,
            "min_aperture_m": problem.min_aperture, "ridge_threshold": problem.ridge_threshold,
            "reach_m": problem.reach, "leakoff": case["leakoff.model"],
            "fracture_length_m": problem.gamma.length,
            "lubrication_rebuilds": problem.rebuilds,
            "injected_volume_m2": problem.injected_volume,
            "fracture_volume_m2": problem.fracture_volume(),
            "leaked_volume_m2": problem.leaked_volume,
            "mass_balance_error_max": float(errors.max()) if len(errors) else 0.0}
    bench = check.summary()
    if bench:
        summary["verification"] = bench
    if output is not None:
        output.write_json("summary.json", summary)
        if case["output.plots"]:
            check.plot(output)
            if field is not None and not bench:  # a benchmark's plot shows its damage itself
                _plot_damage(case, field, table, output)
    say(f"done: {step} steps in {wall:.1f} s" + (
        f"; verification {'PASSED' if bench['passed'] else 'FAILED'}" if bench else ""))
    return Result(case, table, summary, problem, profiles=profiles.tables,
                  fracture=problem.fracture_state() if hydraulic else None)


def _plot_damage(case, field, table, output) -> None:
    """damage.png: the final damage, zoomed on where it is (d > 0.01), with the initial
    cracks and natural fractures drawn on it; and the crack length (damage functional, m) and
    the largest damage against time."""
    xy, d = gather_p1(field.d)  # collective
    if output.comm.rank != 0:
        return
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    fig, (ax, ax_time) = plt.subplots(1, 2, figsize=(13, 4.8),
                                      gridspec_kw={"width_ratios": [1.4, 1]})
    damaged = xy[d > 0.01]
    low, high = (damaged.min(axis=0), damaged.max(axis=0)) if len(damaged) else (
        xy.min(axis=0), xy.max(axis=0))
    margin = 0.25 * max(high - low) + 2 * case["damage.length_scale"]
    near = np.all((xy > low - margin) & (xy < high + margin), axis=1)
    image = ax.tripcolor(Triangulation(xy[near, 0], xy[near, 1]), d[near], shading="gouraud",
                         cmap="inferno_r", vmin=0, vmax=1)
    for crack in case["damage.initial_cracks"]:
        ax.plot(*np.transpose([crack["start"], crack["end"]]), "c-", lw=0.8,
                label="initial crack")
    for fracture in case["natural_fractures"]:
        ax.plot(*np.transpose(fracture["points"]), "c--", lw=0.8,
                label=f"natural fracture ({fracture['seed']})")
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        unique = dict(zip(labels, handles))
        ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper right")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"damage at t = {table.column('time')[-1]:.4g} s")
    fig.colorbar(image, ax=ax, shrink=0.8, label="d")
    t = table.column("time")
    ax_time.plot(t, table.column("crack_length"), "o-", ms=3, label="crack length")
    ax_time.set_xlabel("t [s]")
    ax_time.set_ylabel("crack length (damage functional) [m]")
    other = ax_time.twinx()
    other.plot(t, table.column("damage_max"), "s:", ms=2.5, color="C1")
    other.set_ylabel("max d", color="C1")
    ax_time.set_title("crack length and largest damage")
    fig.suptitle(case["case.name"])
    fig.tight_layout()
    output.save_figure(fig, "damage.png")


def _damage_summary(case, field, table) -> dict:
    """ℓ, h/ℓ, the mesh's effective G_c = G_c (1 + h/(c_w ℓ)) and the final damage metrics."""
    ell, h = case["damage.length_scale"], config.damage_mesh_size(case)
    c_w = damage.NORMALISATION[case["damage.functional"]]
    gc = case["rock.critical_energy_release_rate"]
    summary = {"functional": case["damage.functional"], "split": case["damage.split"],
               "length_scale_m": ell, "h_over_length_scale": h / ell,
               "critical_energy_release_rate_J_per_m2": gc,
               "effective_critical_energy_release_rate_J_per_m2": gc * (1 + h / (c_w * ell)),
               "compression_factor": field.model.compression_factor,
               "damage_max": table.column("damage_max")[-1],
               "crack_length_m": table.column("crack_length")[-1],
               "dissipated_energy_J_per_m": table.column("dissipated_energy")[-1],
               "staggered_iterations_total": int(table.column("staggered_iterations").sum())}
    if case["damage.model"] == "nonlocal":
        summary.update(model="nonlocal", kernel=case["damage.kernel"],
                       horizon_m=case["damage.horizon"],
                       horizon_over_length_scale=case["damage.horizon"] / ell)
    if isinstance(field.model.length_scale, fem.Function):  # ℓ per cell: its extremes
        ell_field = field.model.length_scale
        owned = ell_field.function_space.dofmap.index_map.size_local
        local = ell_field.x.array[:owned]
        comm = ell_field.function_space.mesh.comm
        summary["length_scale_min_m"] = comm.allreduce(local.min(initial=np.inf), op=MPI.MIN)
        summary["length_scale_max_m"] = comm.allreduce(local.max(initial=0.0), op=MPI.MAX)
        summary["h_over_length_scale_max"] = h / summary["length_scale_min_m"]
    for side in config.SIDES:
        name = f"force_{side}"
        if name in [n for n, _ in table.columns]:
            forces = table.column(name)
            summary[f"peak_force_{side}_N_per_m"] = float(np.max(np.abs(forces)))
    return summary


def _heterogeneity_summary(case, multipliers) -> dict:
    """The Weibull law, and per field the statistics of the sampled multipliers."""
    m = case["heterogeneity.weibull_shape"]
    return {"fields": case["heterogeneity.fields"], "weibull_shape": m,
            "index": heterogeneity.weibull_index(m), "seed": case["heterogeneity.seed"],
            "correlation_length_m": case["heterogeneity.correlation_length"],
            "statistics": {name: heterogeneity.field_statistics(
                multipliers[name], m, case["heterogeneity.correlation_length"])
                for name in case["heterogeneity.fields"]}}


def _write_properties(case, field, multipliers, weak_bands, output) -> None:
    """fields/properties.bp (DG0, written once at t = 0): each heterogeneous property in SI
    units (young_modulus Pa, tensile_strength Pa, critical_energy_release_rate J/m², the last
    with the natural fractures' weak bands) and ℓ (m) when it varies per cell."""
    if output is None or (not multipliers and weak_bands is None):
        return
    from dolfinx.io import VTXWriter

    written = []
    for name, multiplier in multipliers.items():
        if name == "G_c" and weak_bands is not None:
            continue  # the field in use, below
        key, label, _ = PROPERTIES[name]
        values = fem.Function(multiplier.function_space, name=label)
        values.x.array[:] = case[key] * multiplier.x.array
        written.append(values)
    if weak_bands is not None:
        written.append(field.model.energy_release_rate)
    if field is not None and isinstance(field.model.length_scale, fem.Function):
        written.append(field.model.length_scale)
    comm = written[0].function_space.mesh.comm
    with VTXWriter(comm, str(output.path("fields/properties.bp")), written,
                   engine="BP4") as writer:
        writer.write(0.0)


def _first_step_diffusion_number(case, problem) -> float:
    """c·Δt/h² of the first step, c = κ M K_v/(K_v + α² M) the consolidation coefficient
    (with the nominal E when E is heterogeneous: the warning is about the typical cell)."""
    rock = problem.rock
    oedometric = rock.lame_lambda + 2 * rock.shear_modulus
    alpha, M = rock.biot_coefficient, rock.biot_modulus
    c = rock.mobility * M * oedometric / (oedometric + alpha**2 * M)
    return c * case["time.dt"] / case["domain.mesh_size"] ** 2


class _FieldWriter:
    """VTX files in fields/: displacement.bp (P2), pore_pressure.bp and damage.bp (P1); after
    the k-th restart NAME.restartK.bp (a VTX file cannot be appended to)."""

    def __init__(self, problem: Poroelasticity, field, output, restarts: int = 0):
        self.problem = problem
        self.writers = []
        if output is None:
            return
        from dolfinx.io import VTXWriter

        self.u = problem.displacement()
        self.p = problem.pore_pressure()
        written = [("displacement", self.u), ("pore_pressure", self.p)]
        if field is not None:
            written.append(("damage", field.d))
        for name, function in written:
            path = output.path(f"fields/{name}{f'.restart{restarts}' if restarts else ''}.bp")
            self.writers.append(VTXWriter(problem.comm, str(path), [function], engine="BP4"))

    def write(self, t: float) -> None:
        if not self.writers:
            return
        self.u.x.array[:] = self.problem.displacement().x.array
        self.p.x.array[:] = self.problem.pore_pressure().x.array
        for writer in self.writers:
            writer.write(t)

    def close(self) -> None:
        for writer in self.writers:
            writer.close()


class _FractureWriter:
    """At every field output, Γ_h at time t (s): fracture/NNNN.json (vertices in m, smoothed
    along the line, and ridge_vertices, where they sit in the bulk mesh; edges, the parent
    facet of each edge in the bulk mesh; at the vertices the fracture pressure in Pa, the
    aperture in m, the fluid volume each holds in m² and when the fracture reached it in s:
    HydraulicFracture.fracture_state) and the same as fracture/NNNN.vtu for ParaView (line
    cells; point data: the values at the vertices; cell data: parent_facet). fracture/index.json lists the JSON
    files with their times, fracture.pvd the VTU files: Γ_h grows, so a VTX file (one mesh)
    cannot hold it."""

    #: the keys of fracture_state that are not one value per vertex
    GEOMETRY = ("vertices", "ridge_vertices", "edges", "parent_facets", "length")

    def __init__(self, problem, output):
        self.problem, self.output = problem, output
        self.active = output is not None and isinstance(problem, coupling.HydraulicFracture)
        self.index: list[dict] = []

    def write(self, t: float) -> None:
        if not self.active:
            return
        state = self.problem.fracture_state()   # gathered: the whole Γ_h on every rank
        stem = f"fracture/{len(self.index):04d}"
        self.output.write_json(f"{stem}.json", {"time_s": t, **state})
        self.output.write_vtu(f"{stem}.vtu", self.mesh(state))
        self.index.append({"time_s": t, "file": f"{stem}.json"})
        self.output.write_json("fracture/index.json", {"outputs": self.index})
        self.output.write_text("fracture.pvd", self.collection())

    @classmethod
    def mesh(cls, state: dict):
        """Γ_h as a meshio mesh: points (x, y, 0) in m, one line cell per edge."""
        import meshio

        vertices = np.asarray(state["vertices"], dtype=float).reshape(-1, 2)
        point_data = {key: np.asarray(value, dtype=float)
                      for key, value in state.items() if key not in cls.GEOMETRY}
        wrong = [key for key, value in point_data.items() if value.shape != (len(vertices),)]
        if wrong:
            raise ValueError(f"fracture state {wrong}: not one value per vertex of Γ_h "
                             f"({len(vertices)}); name them in _FractureWriter.GEOMETRY")
        return meshio.Mesh(
            np.column_stack([vertices, np.zeros(len(vertices))]),
            [("line", np.asarray(state["edges"], dtype=np.int64).reshape(-1, 2))],
            point_data=point_data,
            cell_data={"parent_facet": [np.asarray(state["parent_facets"], dtype=np.int64)]})

    def collection(self) -> str:
        """fracture.pvd: every VTU written so far with its time (s)."""
        datasets = "".join(
            f'    <DataSet timestep="{float(entry["time_s"])!r}" group="" part="0" '
            f'file="{entry["file"].removesuffix(".json")}.vtu"/>\n' for entry in self.index)
        return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                f"  <Collection>\n{datasets}  </Collection>\n</VTKFile>\n")


class _Profiles:
    """profiles/NAME.csv: time, x, y, u_x, u_y, p_m along each requested line."""

    def __init__(self, case, problem, output):
        self.problem, self.output = problem, output
        self.lines = []
        self.tables: dict[str, Table] = {}
        for profile in case["output.profiles"]:
            points = line_points(profile["start"], profile["end"], profile.get("points", 101))
            sampler = PointSampler(problem.domain.mesh, points)
            self.lines.append((profile["name"], points, sampler))
            self.tables[profile["name"]] = Table([("time", "s"), ("x", "m"), ("y", "m"),
                                                  ("u_x", "m"), ("u_y", "m"), ("p_m", "Pa")])

    def write(self, t: float) -> None:
        if not self.lines:
            return
        u = self.problem.displacement()
        p = self.problem.pore_pressure()
        for name, points, sampler in self.lines:
            table = self.tables[name]
            uv, pv = sampler(u), sampler(p)
            for i, (x, y) in enumerate(points):
                table.append({"time": t, "x": x, "y": y, "u_x": uv[i, 0], "u_y": uv[i, 1],
                              "p_m": pv[i]})
            if self.output is not None:
                self.output.write_text(f"profiles/{name}.csv", table.to_csv())
