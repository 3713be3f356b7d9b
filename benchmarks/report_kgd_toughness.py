"""Report section of benchmarks/kgd_toughness.py (results/kgd_toughness.json), used by
report.py."""

from __future__ import annotations

from report import figure, measured, missing, pct, table
from report_kgd import QUANTITIES, late_mean_error

NAME = "kgd_toughness"
SECTION = "[KGD K vertex](#fracture-kgd-k-vertex-at-h--ℓ2-on-four-meshes)"
TITLE = "## Fracture: KGD K vertex at h = ℓ/2, on four meshes\n"


def _worst(res, key: str) -> tuple[float, float]:
    """(largest error over the meshes, its tolerance) of one quantity."""
    checks = [r["errors"][f"{key}_max_relative_error"] for r in res["runs"]]
    return max(c["value"] for c in checks), checks[0]["tolerance"]


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    runs, rows = res["runs"], []
    for key, label in QUANTITIES:
        worst, tolerance = _worst(res, key)
        passing = sum(r["errors"][f"{key}_max_relative_error"]["passed"] for r in runs)
        rows.append([f"KGD K vertex, water, h = ℓ/2 (ℓ = {res['length_scale_m'] * 1e2:g} cm), "
                     f"{label}, each of {len(runs)} meshes",
                     f"within {tolerance:.0%} of {runs[0]['solution']} at K_eff",
                     f"{pct(worst, 1)} at most; {passing} of {len(runs)} meshes pass",
                     "yes" if passing == len(runs) else "**no**", SECTION])
    return rows


def validation_section(res) -> str:
    out = [TITLE]
    if res is None:
        return "\n".join(out) + missing(NAME)
    runs = res["runs"]
    ell = res["length_scale_m"]
    out.append(
        f"**Set-up.** `{res['case']}` (one wing, E' = 56 GPa, K_IC = 1.70 MPa m^0.5, Q0 = 2e-7 "
        f"m²/s total, 120 s) with water ({res['viscosity_Pa_s'] * 1e3:g} cP), ℓ = "
        f"{ell * 1e2:g} cm and h = ℓ/2 within {res['band_width_over_ell']:g}ℓ of the embedded "
        f"crack line: K_m = {runs[0]['K_m']:.1f} ({runs[0]['K_m_effective']:.1f} at K_eff). "
        "The same case on four meshes of the band, h = "
        + ", ".join(f"{r['mesh_size_m'] * 1e3:.1f}" for r in runs) + " mm, each judged alone. "
        "**Reference:** the K vertex (the transition solution of the run's K_m at K_eff = "
        "K_IC sqrt(1 + 3h/(8ℓ)), hfcoupled/analytical.py) at the same fluid volume, over the "
        "second half. **Tolerances** (issue #4, K vertex): l 3 %, w(0) and p(0) 5 %. Why h = "
        "ℓ/2 and why four meshes: at h = ℓ the band is 3 % stiffer than a sharp crack (see "
        "[band compliance](#fracture-compliance-of-a-static-crack-band)), which is what keeps "
        "the [KGD](#fracture-kgd-hydraulic-fractures-from-one-well) water runs at h = ℓ about "
        "3 % long; at h = ℓ/2 it is 1 %, and until git ea3b1a6 the growth stalled for "
        "several steps on some meshes (below).\n")
    out.append(f"**Command.** `{res['command']}`\n")
    rows = []
    for r in runs:
        e = r["max_relative_errors"]
        rows.append([r["name"], f"{r['h_over_ell']:.3f}", str(r["dofs"]),
                     pct(e["half_length"], 1), pct(e["inlet_opening"], 1),
                     pct(e["inlet_net_pressure"], 1), f"{100 * late_mean_error(r):+.1f} %",
                     f"{r['longest_stall_s']:.0f}", f"{r['lefm']['K_I_over_K_eff']:.3f}",
                     f"{r['mass_balance_error_max']:.0e}", str(r["steps"]),
                     f"{r['wall_s']:.0f}", "yes" if r["passed"] else "**no**"])
    out.append(table(["mesh", "h/ℓ", "dofs", "l", "w(0)", "p(0)", "l, mean",
                      f"longest stall [s] (l grows < {0.1 * ell * 1e3:g} mm)", "K_I / K_eff",
                      "mass balance", "steps", "wall [s]", "passed"], rows) + "\n")
    out.append("l, w(0), p(0): the largest relative errors over the second half; l, mean: the "
               "signed mean over it; K_I / K_eff: the final state's stress intensity from its "
               "own pressure on Γ_h (kgd.py's LEFM check).\n")
    out.append(
        "What made a mesh stall was Γ_h, not the band (found by hand in the fields of the "
        "stalled runs, git 9ef48de and 84b0345). Within a step Γ_h only grows, and where the "
        "band's new tip lay on the next row of mesh vertices the old tip's path stayed as a "
        "spur beside the new one: the two shared the band's opening, each read an aperture "
        "of ~0 (3e-7 against 1e-5 m), and the fluid could not reach the tip (h = 9.8 and "
        "10.1 mm stalled so for up to 11 s, p(0) 13 % high); and where the ridge stepped onto "
        "the next row at its last vertex, Γ_h ended in a 45° kink whose last apertures read "
        "half their neighbours' (h = 10.0 mm, 8 s at l = 0.32 m). Since git ea3b1a6 a grown "
        "Γ_h drops dead ends that are neither a tip nor a source, and since 84b0345 its "
        "smoothing fits a line to each vertex's window, so the tips are smoothed too "
        "(hfcoupled/fracture.py; tests/test_fracture.py). Restarted from the h = 10.0 mm "
        "run's step before its stall with the smoothing alone, the crack grew on at once.\n")
    out.append(figure(NAME, "KGD K vertex at h = ℓ/2 on four meshes: l, w(0), p(0)"))
    out.append(measured(res))
    return "\n".join(out)
