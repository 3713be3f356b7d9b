"""KGD demo: run time, iterations and cost split, with each fracture linear solver, on 1 and 2 ranks.

demos/kgd.toml as shipped (500 cP, h = ℓ = 1 cm, 120 s; what `make demo` runs) with
``solver.fracture_linear = "mumps"`` (MUMPS LU, the default) and ``"fieldsplit"`` (GMRES with
the Schur fieldsplit preconditioner), each on 1 and on 2 MPI ranks. The runs go one at a
time, so that each has the machine to itself. Wall time of rank 0 split by
benchmarks/_worker.py's timers: the (u, p_m, p_f) Newton's residual and Jacobian assembly,
the aperture operator and load built for each solve, the rest of the Newton (linear solves,
SNES), the damage solves, the extraction and rebuild of Γ_h, and the remainder (output,
records, set-up). Reference for the consistency check: the 1-rank MUMPS run's l(t); issue
#4 asks for the demo's l(t) on 2 ranks within 1 % of 1 rank (benchmarks/kgd.py judges it;
here every run is compared, the iterative solver's too).

    .venv/bin/python benchmarks/kgd_cost.py       # ~20 min on 2 cores (four runs in turn)
"""

from __future__ import annotations

import sys
import time

import _common as C
from kgd import COLUMNS, RANKS_TOLERANCE, rank_difference

NAME = "kgd_cost"
CASE = "demos/kgd.toml"
SOLVERS = ["mumps", "fieldsplit"]
RANKS = [1, 2]
#: the split of rank 0's wall time, in the order of the figure's bars
PARTS = ["assembly", "aperture operator", "linear solve + rest of Newton", "damage",
         "extraction", "other"]


def spec(solver: str, ranks: int) -> dict:
    return {"name": f"{solver}, {ranks} rank{'s' if ranks > 1 else ''}", "case": CASE,
            "columns": COLUMNS, "timers": True, "set": {"solver.fracture_linear": solver}}


def cost_split(out: dict) -> dict:
    """Seconds of rank 0's wall time in each of :data:`PARTS`."""
    split, wall = out["split_s"], out["wall_s"]
    newton = split["mechanics_solve_s"]
    assembly = split["fracture_residual_assembly_s"] + split["fracture_jacobian_assembly_s"]
    operators = split["fracture_operators_s"]
    damage, extraction = split["damage_solve_s"], split["fracture_extraction_s"]
    return dict(zip(PARTS, [assembly, operators, max(newton - assembly - operators, 0.0),
                            damage, extraction,
                            max(wall - newton - damage - extraction, 0.0)]))


def digest(out: dict) -> dict:
    c = out["columns"]
    return {"name": out["name"], "solver": out["spec"]["set"]["solver.fracture_linear"],
            "ranks": out["ranks"], "dofs": out["summary"]["dofs"], "wall_s": out["wall_s"],
            "steps": len(c["time"]) - 1, "newton_iterations": int(sum(c["newton_iterations"])),
            "linear_iterations": int(sum(c["linear_iterations"])),
            "staggered_iterations": int(sum(c["staggered_iterations"])),
            "cutbacks": int(sum(c["cutbacks"])), "split_s": cost_split(out),
            "passed": out["summary"]["verification"]["passed"], "columns": c,
            "versions": out["versions"]}


def compute(jobs: int) -> dict:
    del jobs  # one run at a time: each alone on the machine
    started = time.perf_counter()
    if C.under_mpiexec() or C.mpiexec() is None:
        raise SystemExit(f"benchmarks/{NAME}.py starts mpiexec itself: run it without mpiexec, "
                         "with an mpiexec on PATH or in the venv")
    runs = []
    for ranks in RANKS:
        outs = C.run_specs([spec(s, ranks) for s in SOLVERS], 1, label=NAME,
                           launcher=None if ranks == 1 else C.mpiexec() + ["-n", str(ranks)])
        runs += [digest(out) for out in outs]
    for run in runs:
        run["difference_from_reference"] = rank_difference(runs[0], run)
    return {"benchmark": NAME, "machine": C.machine(), "versions": runs[0]["versions"],
            "wall_s": time.perf_counter() - started, "case": CASE, "runs": runs,
            "tolerance": RANKS_TOLERANCE,
            "command": f".venv/bin/python benchmarks/{NAME}.py"}


def plot(res: dict) -> None:
    """One stacked bar of rank 0's wall time per run."""
    plt = C.pyplot()
    runs = res["runs"]
    fig, ax = plt.subplots(figsize=(8, 0.6 * len(runs) + 1.6))
    left = [0.0] * len(runs)
    for k, part in enumerate(PARTS):
        widths = [r["split_s"][part] for r in runs]
        ax.barh(range(len(runs)), widths, left=left, color=f"C{k}", label=part)
        left = [a + b for a, b in zip(left, widths)]
    ax.set_yticks(range(len(runs)), [r["name"] for r in runs])
    ax.invert_yaxis()
    ax.set_xlabel("wall time of rank 0 [s]")
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.25))
    ax.set_title(f"KGD demo ({res['case']}): cost split", fontsize=9)
    fig.tight_layout()
    C.save_figure(fig, f"{NAME}.png")


def main(argv=None) -> int:
    return C.benchmark_main(NAME, __doc__.splitlines()[0], compute, plot, argv, jobs_default=1)


if __name__ == "__main__":
    sys.exit(main())
