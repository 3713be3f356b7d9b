"""Report section of benchmarks/kgd_leakoff.py (results/kgd_leakoff.json), used by report.py."""

from __future__ import annotations

import numpy as np

from report import figure, measured, missing, pct, table
from report_kgd import late_mean_error

NAME = "kgd_leakoff"
SECTION = "[KGD leak-off](#fracture-kgd-with-carter-leak-off)"
TITLE = "## Fracture: KGD with Carter leak-off\n"


def _error(run) -> dict:
    return run["errors"]["half_length_max_relative_error"]


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    return [[f"KGD Carter leak-off, {r['name']}, l", f"within {_error(r)['tolerance']:.0%} "
             "of the leak-off limit Q0 sqrt(t)/(2π C_L)", pct(_error(r)["value"], 1),
             "yes" if _error(r)["passed"] else "**no**", SECTION] for r in res["runs"]]


def _peak_time(run: dict) -> float:
    """When l is farthest from the reference over the compared times (s)."""
    c = run["columns"]
    t = np.asarray(c["time"], dtype=float)
    late = t >= run["compared_from_s"]
    error = np.abs(np.asarray(c["half_length"])[late] / np.asarray(
        c["half_length_reference"])[late] - 1)
    return float(t[late][np.argmax(error)])


def validation_section(res) -> str:
    out = [TITLE]
    if res is None:
        return "\n".join(out) + missing(NAME)
    out.append(
        f"**Set-up.** `{res['case']}`: one wing of a plane-strain fracture (the well on the "
        "symmetry line x = 0), E' = 56 GPa, K_IC = 1.70 MPa m^0.5, Q0 = 1e-5 m²/s (total), "
        "μ = 0.06 cP, Carter leak-off C_L = 7.7e-5 m/s^0.5 per face; the initial crack (Γ_h "
        "0.06 m) has leaked for T = 9.4 s, the limit solution's age at that length; 60 s; on "
        "the demo's mesh and with ℓ and h halved. **Reference:** the leak-off-dominated limit "
        "l = Q0 sqrt(t_eff)/(2π C_L), t_eff = t + T + V_0/Q0 (all the injected fluid leaked "
        "by Carter's law over the whole crack; `kgd_leakoff_vertex` in "
        "hfcoupled/analytical.py), the largest error over the second half. **Tolerance** "
        f"(issue #4): l within {res['tolerance']:.0%}. w(0) and p(0) against the "
        "toughness-dominated leak-off vertex K̃ at K_eff are given for information.\n")
    rows = []
    for r in res["runs"]:
        e, lefm = r["max_relative_errors"], r["lefm"]
        lo, hi = r["efficiency_second_half"]
        rows.append([r["name"], str(r["dofs"]), pct(e["half_length"], 1),
                     pct(e["inlet_opening"], 1), pct(e["inlet_net_pressure"], 1),
                     f"{lo:.1%}–{hi:.1%}", f"{lefm['K_I_over_K_eff']:.3f}",
                     f"{r['mass_balance_error_max']:.0e}", str(r["steps"]),
                     f"{r['wall_s']:.0f}", "yes" if _error(r)["passed"] else "**no**"])
    out.append(table(["mesh", "dofs", "l", "w(0) (K̃)", "p(0) (K̃)", "efficiency",
                      "K_I / K_eff", "mass balance", "steps", "wall [s]", "l passed"], rows)
               + "\n")
    out.append(figure(NAME, "KGD with Carter leak-off: l, w(0), p(0) against the limit"))
    out.append(
        "The efficiency is the fluid stored in the fracture over the fluid injected (and "
        "initially held) over the second half: the closer to 0, the closer the run is to the "
        "limit, which has none. Carter's leak of a vertex is limited to what reaches it "
        "(hfcoupled/lubrication.py): without that the run did not get past breakdown.\n")
    def start_error(run: dict) -> float:  # l against the reference at t = 0
        c = run["columns"]
        return c["half_length"][0] / c["half_length_reference"][0] - 1

    starts = ", ".join(f"{r['name']} {100 * start_error(r):+.1f} %" for r in res["runs"])
    out.append(
        "**The initial crack (not the cause).** The case's initial crack age T is the limit's "
        "age at the initial Γ_h of the demo's mesh; Γ_h's initial extent depends on ℓ (the "
        "drawn crack plus the band's reach), so at t = 0 l is off the reference by " + starts
        + ". That was not why the ℓ = 5 mm crack ran ahead of the limit (before git 81852db, "
        "below): the same run "
        "with T = 7.32 s, the limit's age at its own initial Γ_h (0.0563 m; l at t = 0 on the "
        "reference), was +4.2, +6.1, +6.6 % off at t = 6.7, 10.1, 14.1 s, more than this run "
        "(+2.9 % at 14.1 s; measured by hand, git 61b184a, stopped there). Nor the initial "
        "crack's length: drawn 0.0574 m long at ℓ = 5 mm, so that its initial Γ_h (0.0637 m) "
        "is the reference's at t = 0 (−0.2 %), the run's l was up to 6.5 % off over the second "
        "half (5.8 % with the 0.05 m crack). The limiter removes about the same share of "
        "Carter's leak on both meshes (6.6 % at 1 cm, 7.5 % at 5 mm, 6.2 % with the longer "
        "crack; a probe of each accepted step's leak before and after it; its totals missed part "
        "of the leak: the timeseries' leaked volumes by t = 60 s are 2.96e-4 m² on both "
        "meshes, all but the 1.5–2 % stored); a limiter that acts less (δ = 0.02) made the "
        "1 cm crack 7 % short by t = 11 s. (Measured by hand, git 2d8384a.)\n")
    means = " and ".join(f"{100 * late_mean_error(r):+.1f} % ({r['name']})"
                         for r in res["runs"])
    peaks = ", ".join(f"{r['name']} {pct(r['max_relative_errors']['half_length'], 1)} at "
                      f"t = {_peak_time(r):.0f} s" for r in res["runs"])
    out.append(
        "**Carter's clock after a rebuild (fixed).** The fracture output's arrival times "
        "(`arrival_time`, git 9d3af2f) showed a rebuilt Γ_h restarting Carter's clock t_0 at "
        "vertices its path had only moved to (the next row of mesh vertices): by t = 60 s the "
        "1 cm run's vertices at x = 0.09 and 0.11 m were 5.6 and 7.5 s younger than the "
        "limit's ages there (their neighbours 0.4–2.8 s), the 5 mm run's two vertices 18.9 "
        "and 14.1 s younger. A vertex so reset leaks Carter's early, fast rate again, which "
        "at 1 cm offset part of what the limiter removes. Since git 81852db a rebuilt Γ_h "
        "keeps the ages where the old one covered it (`LubricationMesh.reached`). The table's "
        "runs have it, and demos/kgd.toml's 8 m × 16 m half plane (git a7adcd6; the crack "
        "stores 2 % of its fluid). The two meshes now agree "
        "on average: l " + means + " over the second half, against −1.4 % and +3.6 % before "
        "the fix (git 9d3af2f); long on both, as a crack whose leak the limiter cuts (above) "
        "must be to lose the injected fluid. The largest errors are peaks of the tip's "
        "stick-slip: " + peaks + ". On the 2 m × 4 m half plane the 1 cm run was 3.4 % off at "
        "most, +1.8 % on average (by hand, git 81852db): which of the larger plane and its new "
        "mesh moves it is not measured. The 1 cm run's largest error was 6.4 % (at t = 57 s) "
        "before Γ_h's tips were mended for the K vertex (git 84b0345, ea3b1a6: its tips "
        "smoothed, its dead ends pruned); the 5 mm run's 4.8 %. Open: the leak the limiter "
        "removes.\n")
    out.append(measured(res))
    return "\n".join(out)
