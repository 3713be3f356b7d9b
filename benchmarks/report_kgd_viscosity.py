"""Report section of benchmarks/kgd_viscosity.py (results/kgd_viscosity.json), used by
report.py."""

from __future__ import annotations

from report import figure, measured, missing, pct, table
from report_kgd import QUANTITIES, late_mean_error

NAME = "kgd_viscosity"
SECTION = "[KGD M vertex](#fracture-kgd-m-vertex-in-a-weak-band)"
TITLE = "## Fracture: KGD M vertex, in a weak band\n"


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    run, rows = res["runs"][0], []
    for key, label in QUANTITIES:
        check = run["errors"][f"{key}_max_relative_error"]
        rows.append([f"KGD M vertex, 500 cP, h = ℓ = 1 cm (K_m = {run['K_m']:.2f}), {label}",
                     f"within {check['tolerance']:.0%} of the M vertex",
                     pct(check["value"], 1), "yes" if check["passed"] else "**no**", SECTION])
    return rows


def validation_section(res) -> str:
    out = [TITLE]
    if res is None:
        return "\n".join(out) + missing(NAME)
    run = res["runs"][0]
    out.append(
        f"**Set-up.** `{res['case']}`: one wing, E' = 56 GPa, μ = 500 cP, Q0 = 2.7e-5 m²/s "
        "total, 100 s, h = ℓ = 1 cm; the crack in a weak band on its line (natural_fractures, "
        "seed = 'weak', G_c × 0.25 within 2ℓ of it: K_IC = 1.70 MPa m^0.5 in the band, 3.40 "
        f"around it), K_m = {run['K_m']:.2f} ({run['K_m_effective']:.2f} at K_eff); an "
        "initial crack of 2 m (l/ℓ = 200) holding 0.56 times the vertex's own pressure; "
        "damage.staggering = 'one_pass', Δt <= 0.5 s. **Reference:** the M vertex "
        "(hfcoupled/analytical.py, kgd_viscosity_vertex; zero toughness) at the same fluid "
        "volume, over the second half. **Tolerances** (issue #4, M vertex): l 5 %, w(0) 5 %, "
        "p(0) 10 %. Why the band: without it the tip branched off the line at t ≈ 14 s (see "
        "the M-vertex trials in the [KGD](#fracture-kgd-hydraulic-fractures-from-one-well) "
        "section); the KGD solutions have a straight crack, and the band prescribes that "
        "path. Why one_pass: the iterated staggering did not converge at the viscous tip.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    e = run["max_relative_errors"]
    rows = [[run["name"], str(run["dofs"]), pct(e["half_length"], 1),
             pct(e["inlet_opening"], 1), pct(e["inlet_net_pressure"], 1),
             f"{100 * late_mean_error(run):+.1f} %", f"{run['lefm']['K_I_over_K_eff']:.3f}",
             f"{run['mass_balance_error_max']:.0e}", str(run["steps"]),
             f"{run['wall_s']:.0f}", "yes" if run["passed"] else "**no**"]]
    out.append(table(["run", "dofs", "l", "w(0)", "p(0)", "l, mean", "K_I / K_eff",
                      "mass balance", "steps", "wall [s]", "passed"], rows) + "\n")
    out.append("l, w(0), p(0): the largest relative errors over the second half; l, mean: the "
               "signed mean over it; K_I / K_eff: the final state's stress intensity from its "
               "own pressure on Γ_h (kgd.py's LEFM check; the M vertex's is 0, the band's "
               "crack still grows at its toughness).\n")
    out.append(figure(NAME, "KGD M vertex in a weak band: l, w(0), p(0)"))
    out.append(measured(res))
    return "\n".join(out)
