"""Report section of benchmarks/kgd_viscosity.py (results/kgd_viscosity.json), used by
report.py."""

from __future__ import annotations

from report import figure, measured, missing, pct, table
from report_kgd import QUANTITIES, late_mean_error

NAME = "kgd_viscosity"
SECTION = "[KGD M vertex](#fracture-kgd-m-vertices-in-a-weak-band)"
TITLE = "## Fracture: KGD M vertices, in a weak band\n"


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    rows = []
    for run in res["runs"]:
        km = f", K_m = {run['K_m']:.2f}" if run.get("K_m") is not None else ""
        for key, label in QUANTITIES:
            check = run["errors"].get(f"{key}_max_relative_error")
            if check is None:
                continue
            rows.append([f"KGD {run['name']}, h = ℓ = 1 cm{km}, {label}",
                         f"within {check['tolerance']:.0%} of the {run['solution']} vertex",
                         pct(check["value"], 1), "yes" if check["passed"] else "**no**",
                         SECTION])
    return rows


def validation_section(res) -> str:
    out = [TITLE]
    if res is None:
        return "\n".join(out) + missing(NAME)
    newtonian = res["runs"][0]
    out.append(
        f"**Set-up.** `{newtonian['case']}`: one wing, E' = 56 GPa, μ = 500 cP, Q0 = 2.7e-5 "
        "m²/s total, 100 s, h = ℓ = 1 cm; the crack in a weak band on its line "
        "(natural_fractures, seed = 'weak', G_c × 0.25 within 2ℓ of it: K_IC = 1.70 MPa m^0.5 "
        f"in the band, 3.40 around it), K_m = {newtonian['K_m']:.2f} "
        f"({newtonian['K_m_effective']:.2f} at K_eff); an initial crack of 2 m (l/ℓ = 200) "
        "holding 0.56 times the vertex's own pressure, 50 % longer than the vertex at its "
        "fluid volume; damage.staggering = 'one_pass', Δt <= 0.5 s. The power-law run "
        f"(`{res['runs'][-1]['case']}`) is the same with n = 0.8, K = 1.84 Pa s^n (K_m "
        "0.42–0.40, the case file). **References:** the M vertex and the power-law M vertex "
        "(hfcoupled/analytical.py; zero toughness) at the same fluid volume, over the second "
        "half. **Tolerances** (issue #4): M vertex l 5 %, w(0) 5 %, p(0) 10 %; power law l "
        "5 %. Why the band: without it the tip branched off the line at t ≈ 14 s (the "
        "M-vertex trials in the [KGD](#fracture-kgd-hydraulic-fractures-from-one-well) "
        "section); the KGD solutions have a straight crack, and the band prescribes that "
        "path. Why one_pass: the iterated staggering did not converge at the viscous tip.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    rows = []
    for run in res["runs"]:
        e = run["max_relative_errors"]
        rows.append([run["name"], run["solution"], str(run["dofs"]), pct(e["half_length"], 1),
                     pct(e["inlet_opening"], 1), pct(e["inlet_net_pressure"], 1),
                     f"{100 * late_mean_error(run):+.1f} %",
                     f"{run['lefm']['K_I_over_K_eff']:.3f}",
                     f"{run['mass_balance_error_max']:.0e}", str(run["steps"]),
                     f"{run['wall_s']:.0f}", "yes" if run["passed"] else "**no**"])
    out.append(table(["run", "reference", "dofs", "l", "w(0)", "p(0)", "l, mean",
                      "K_I / K_eff", "mass balance", "steps", "wall [s]", "passed"], rows) + "\n")
    out.append("l, w(0), p(0): the largest relative errors over the second half (judged: l, "
               "w(0), p(0) for the M vertex, l for the power law); l, mean: the signed mean "
               "over it; K_I / K_eff: the final state's stress intensity from its own pressure "
               "on Γ_h (kgd.py's LEFM check). The vertices' own K_I is 0, by the singular "
               "suction at their tips; sampled at Γ_h's vertices that suction is lost between "
               "them, and the M vertex's own pressure so sampled at l = 2 m gives 1.6–1.8 "
               "K_eff: the check does not apply here.\n")
    out.append(figure(NAME, "KGD M vertices in a weak band: l, w(0), p(0)"))
    out.append(measured(res))
    return "\n".join(out)
