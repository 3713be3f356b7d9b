"""Report section of benchmarks/kgd_cost.py (results/kgd_cost.json), used by report.py."""

from __future__ import annotations

from report import figure, measured, missing, table

from kgd_cost import PARTS

NAME = "kgd_cost"


def performance_section(res) -> str:
    out = ["## KGD demo: run time and cost split\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
    runs = res["runs"]
    out.append(
        f"`{res['case']}` as `make demo` runs it (500 cP, h = ℓ = 1 cm, 120 s) with each "
        "fracture linear solver (`solver.fracture_linear`): `mumps` (MUMPS LU, the default) "
        "and `fieldsplit` (GMRES, the Schur fieldsplit preconditioner), on 1 and 2 MPI ranks, "
        "one run at a time. Rank 0's wall time is split into the (u, p_m, p_f) Newton's "
        "residual and Jacobian assembly, the aperture operator and load built for each "
        "solve, the rest of that Newton (the linear solves and SNES), the damage "
        "minimisations, the extraction and rebuild of Γ_h, and the remainder (output, "
        "records, set-up). The last column is the largest difference of l(t) from the "
        "1-rank MUMPS run over the second half "
        f"(issue #4: within {res['tolerance']:.0%} between 1 and 2 ranks). Before git "
        "8d1b893, which compiles the aperture operator's forms once, the 1-rank MUMPS run "
        "took 284 s, 89 s (31 %) of it in the aperture operator (benchmarks/kgd.py's run at "
        "git 4cb92a5, sharing the machine with another run).\n")
    out.append(f"**Command.** `{res['command']}`\n")
    rows = []
    for r in runs:
        share = lambda x: f"{x:.0f} s ({x / r['wall_s']:.0%})"  # noqa: E731
        rows.append([r["solver"], str(r["ranks"]), str(r["dofs"]), f"{r['wall_s']:.0f}",
                     str(r["steps"]), str(r["newton_iterations"]), str(r["linear_iterations"]),
                     str(r["staggered_iterations"]), str(r["cutbacks"]),
                     *[share(r["split_s"][p]) for p in PARTS],
                     f"{r['difference_from_reference']:.1e}",
                     "yes" if r["passed"] else "**no**"])
    out.append(table(["solver", "ranks", "dofs", "wall [s]", "steps", "Newton its", "KSP its",
                      "staggered its", "cut-backs", *PARTS, "l vs 1-rank MUMPS",
                      "verification passed"], rows) + "\n")
    by = {(r["solver"], r["ranks"]): r for r in runs}
    speedups = [f"{solver} {by[solver, 1]['wall_s'] / by[solver, 2]['wall_s']:.2f}"
                for solver in dict.fromkeys(r["solver"] for r in runs)
                if (solver, 1) in by and (solver, 2) in by]
    if speedups:
        text = "Speed-up on 2 ranks (1-rank wall time over 2-rank): " + ", ".join(speedups) + "."
        if ("mumps", 1) in by and ("mumps", 2) in by:
            one, two = by["mumps", 1]["split_s"], by["mumps", 2]["split_s"]
            text += (f" With MUMPS the assembly takes {two['assembly']:.0f} s on 2 ranks "
                     f"against {one['assembly']:.0f} s on 1, the aperture operator "
                     f"{two['aperture operator']:.0f} s against {one['aperture operator']:.0f} "
                     f"s, the linear solves {two['linear solve + rest of Newton']:.0f} s "
                     f"against {one['linear solve + rest of Newton']:.0f} s")
            main = ["assembly", "aperture operator", "linear solve + rest of Newton"]
            if all(two[p] >= one[p] for p in main):
                text += (f": on this {by['mumps', 1]['dofs']}-dof mesh none of them gets "
                         "faster on 2 ranks (why the assembly does not is not investigated)")
            text += "."
        out.append(text + "\n")
    out.append(figure(NAME, "KGD demo: cost split of each run"))
    out.append(measured(res))
    return "\n".join(out)
