"""One benchmark run: ``python benchmarks/_worker.py SPEC.json OUT.json`` (also under mpiexec).

SPEC is a JSON object:

- ``case``: case file, relative to the repository root (e.g. ``demos/terzaghi.toml``);
- ``set``: ``{dotted key: value}`` overrides (as ``--set`` on the command line);
- ``end_at_degree`` (Terzaghi, optional): ``time.end`` = the time of that consolidation degree;
- ``diffusion_number`` (optional): ``time.dt`` = D h² / c with h = ``domain.mesh_size`` and c
  the consolidation coefficient of the case's rock;
- ``columns``: time-series columns to return;
- ``profiles`` (optional, true): return the ``output.profiles`` tables too (all columns);
- ``fracture`` (optional, true): return the final Γ_h with p_f and w (fluid-driven fractures);
- ``timers`` (optional, true): measure the wall time spent in the (u, p_m) Newton solves
  (``Poroelasticity.apply_load``, ``step``, ``resolve``) and in the damage minimisations
  (``DamageField.solve``), by wrapping those methods in this process only; for a
  fluid-driven fracture also, within the Newton, the operators of each solve (the aperture
  matrix), the residual and the Jacobian assembly, and, outside it, the extraction and
  rebuild of Γ_h (``HydraulicFracture.update_fracture``).

OUT (written by rank 0) holds the resolved overrides, ``summary`` (as summary.json),
the requested ``columns`` (and ``profiles``), ``wall_s`` (the run, measured here), with
``timers`` the ``split_s`` of that wall time (rank 0's), and library versions.
"""

from __future__ import annotations

import functools
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def prepare(spec: dict):
    """The validated case of a spec (with its derived overrides) and those overrides."""
    from hfcoupled import analytical, config, verification

    case = config.load(ROOT / spec["case"])
    overrides = dict(spec.get("set", {}))
    case = case.with_overrides(overrides)
    if "end_at_degree" not in spec and "diffusion_number" not in spec:
        return case, overrides  # (a dry rock, α = 0, has no consolidation coefficient)
    if "end_at_degree" in spec:
        solution = analytical.Terzaghi(verification.material(case), case["domain.height"],
                                       case["boundary.top.normal_stress"])
        overrides["time.end"] = solution.time_for_degree(spec["end_at_degree"])
    if "diffusion_number" in spec:
        c = verification.material(case).consolidation_coefficient  # needs α > 0
        overrides["time.dt"] = spec["diffusion_number"] * case["domain.mesh_size"] ** 2 / c
    case = case.with_overrides(overrides)
    return case, overrides


def versions() -> dict:
    import dolfinx
    from petsc4py import PETSc

    import hfcoupled

    return {"hfcoupled": hfcoupled.__version__, "dolfinx": dolfinx.__version__,
            "petsc": ".".join(str(v) for v in PETSc.Sys.getVersion())}


def install_timers() -> dict:
    """Wrap the solver entry points so that their wall time (s) adds up in the returned dict."""
    from hfcoupled.damage import DamageField
    from hfcoupled.poroelasticity import Poroelasticity

    totals = {"mechanics_solve_s": 0.0, "damage_solve_s": 0.0}

    def timed(cls, name, key):
        original = getattr(cls, name)

        @functools.wraps(original)
        def wrapper(*args, **kwargs):
            started = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                totals[key] += time.perf_counter() - started

        setattr(cls, name, wrapper)

    for name in ("apply_load", "step", "resolve"):  # each calls Newton once, none the others
        timed(Poroelasticity, name, "mechanics_solve_s")
    timed(DamageField, "solve", "damage_solve_s")
    # a fluid-driven fracture: parts of mechanics_solve_s (its (u, p_m, p_f) Newton), and the
    # extraction of Γ_h with the rebuild of its spaces and operators (outside it)
    from hfcoupled.coupling import HydraulicFracture

    totals.update({"fracture_operators_s": 0.0, "fracture_residual_assembly_s": 0.0,
                   "fracture_jacobian_assembly_s": 0.0, "fracture_extraction_s": 0.0})
    timed(HydraulicFracture, "_prepare", "fracture_operators_s")
    timed(HydraulicFracture, "_snes_residual", "fracture_residual_assembly_s")
    timed(HydraulicFracture, "_snes_jacobian", "fracture_jacobian_assembly_s")
    timed(HydraulicFracture, "update_fracture", "fracture_extraction_s")
    return totals


def run(spec: dict) -> dict:
    import hfcoupled
    from mpi4py import MPI

    case, overrides = prepare(spec)
    split = install_timers() if spec.get("timers") else None
    MPI.COMM_WORLD.barrier()
    started = time.perf_counter()
    # "output": a directory (from the repository's root) that the run writes as the CLI's
    # would, its time series and checkpoint each step (a long run shows its progress there)
    output = ROOT / spec["output"] if spec.get("output") else None
    result = hfcoupled.run(case, output_dir=output, overwrite=True, quiet=True)
    wall = MPI.COMM_WORLD.allreduce(time.perf_counter() - started, op=MPI.MAX)
    columns = {name: result.timeseries.column(name).tolist() for name in spec.get("columns", [])}
    out = {"name": spec.get("name", ""), "spec": spec, "overrides": overrides,
           "summary": result.summary, "columns": columns, "wall_s": wall,
           "ranks": MPI.COMM_WORLD.size, "versions": versions()}
    if spec.get("profiles"):
        out["profiles"] = {name: {column: table.column(column).tolist()
                                  for column, _ in table.columns}
                           for name, table in result.profiles.items()}
    if spec.get("fracture"):
        out["fracture"] = result.fracture
    if split is not None:
        out["split_s"] = split
    return out


def main(argv: list[str]) -> int:
    import hfcoupled  # noqa: F401  (the PyPI wheel needs it imported before petsc4py)
    from mpi4py import MPI

    spec_path, out_path = argv
    out = run(json.loads(Path(spec_path).read_text()))
    if MPI.COMM_WORLD.rank == 0:
        tmp = Path(out_path).with_suffix(".tmp")
        tmp.write_text(json.dumps(out, allow_nan=True))
        tmp.replace(out_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
