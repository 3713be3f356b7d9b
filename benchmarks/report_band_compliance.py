"""Report section of benchmarks/band_compliance.py (results/band_compliance.json), used by
report.py."""

from __future__ import annotations

from report import figure, measured, missing, pct, span, table

NAME = "band_compliance"
SECTION = "[band compliance](#fracture-compliance-of-a-static-crack-band)"
TITLE = "## Fracture: compliance of a static crack band\n"
KGD = "[KGD](#fracture-kgd-hydraulic-fractures-from-one-well)"


def _h(h_over_ell: float) -> str:
    return "h = ℓ" if h_over_ell == 1 else f"h = ℓ/{1 / h_over_ell:g}"


def _d(fitted: dict) -> str:
    return f"{100 * fitted['D']:.1f} ± {100 * fitted['D_standard_error']:.1f} %"


def _points(res) -> list[list[dict]]:
    """The runs grouped by (h/ℓ, ℓ), in the JSON's order (the KGD mesh first in each)."""
    groups: dict[tuple, list[dict]] = {}
    for r in res["runs"]:
        groups.setdefault((r["h_over_ell"], r["ell_m"]), []).append(r)
    return list(groups.values())


def summary_rows(res) -> list[list[str]]:
    if res is None:
        return []
    fits, n = res["fits"], len(res["setup"]["meshes"])
    ells = res["setup"]["ells_m"]
    return [[f"static crack band's area vs Sneddon's, fitted 1 − D + c ℓ/a (ℓ = "
             f"{min(ells) * 1e3:g}–{max(ells) * 1e3:g} mm, {n} meshes each)", "study",
             ", ".join(f"{_h(float(h))}: D = {_d(fitted)}" for h, fitted in fits.items()),
             "—", SECTION]]


def validation_section(res) -> str:
    out = [TITLE]
    if res is None:
        return "\n".join(out) + missing(NAME)
    s, fits = res["setup"], res["fits"]
    a, meshes = s["half_length_m"], list(s["meshes"])
    out.append(
        f"**Set-up.** `{s['case']}`: a crack band drawn from the symmetry line x = 0 to "
        f"a = {a:g} m along the embedded line of the KGD demo's {s['width_m']:g} m × "
        f"{s['height_m']:g} m half plane (one wing of a crack of half-length a, the demo's at "
        f"the end of its run), held at a uniform fracture pressure p = "
        f"{s['pressure_Pa'] / 1e6:g} MPa (`fracture.flow = \"pressure\"`, below breakdown: it "
        f"does not grow), dry rock, E' = {s['plane_strain_modulus_Pa'] / 1e9:g} GPa. ℓ = "
        + ", ".join(f"{ell * 1e3:g}" for ell in s["ells_m"]) + " mm at h = ℓ and h = ℓ/2, the "
        f"band's refinement h within {s['band_width_over_ell']:g}ℓ of the line. The area is the "
        "fluid the band holds (`fracture_volume`); Γ_h's length is the lubrication mesh's, its "
        "tip moved to where d falls to d_c. Each (ℓ, h) runs on "
        f"{len(meshes)} meshes: the KGD demo's (far field {s['far_mesh_size_m']:g} m, the "
        "refinement to x = 0.5 m) and three that differ from it only away from the band: "
        + "; ".join(meshes[1:]) + ". **Reference:** Sneddon's sharp crack of the drawn "
        "half-length, one wing's area π p a²/E' (`sneddon_opening` in hfcoupled/analytical.py, "
        "integrated). A study, no tolerance: the reading is the fit ratio = 1 − D + c ℓ/a per "
        "h/ℓ (least squares over all meshes), D the band's stiffness that remains as ℓ → 0, "
        "c ℓ/a the compliance its overshoot past the drawn tip adds.\n")
    out.append(f"**Command.** `{res['command']}`\n")
    rows = []
    for rs in _points(res):
        kgd, ratios = rs[0], [r["area_ratio"] for r in rs]
        rows.append([f"{kgd['ell_m'] * 1e3:g}", f"{kgd['h_m'] * 1e3:g}", f"{kgd['dofs']}",
                     f"{kgd['area_ratio']:.4f}", f"{sum(ratios) / len(ratios):.4f}",
                     f"{min(ratios):.4f}–{max(ratios):.4f}",
                     f"{kgd['overshoot_over_ell']:.2f}", f"{kgd['wall_s']:.0f}"])
    out.append(table(["ℓ [mm]", "h [mm]", "dofs", "area / Sneddon, KGD mesh",
                      f"mean of {len(meshes)} meshes", "range", "Γ_h past the tip / ℓ",
                      "wall [s]"], rows) + "\n")
    out.append("dofs, Γ_h and wall: the KGD mesh's run (one rank). Fits, all meshes and the KGD "
               "mesh alone:\n")
    out.append(table(["", "D", "c", "rms residual", "KGD mesh alone: D", "c"], [
        [_h(float(h)), _d(f_), f"{f_['c']:.2f} ± {f_['c_standard_error']:.2f}",
         pct(f_["rms_residual"], 2), pct(res["fits_kgd_mesh"][h]["D"], 1),
         f"{res['fits_kgd_mesh'][h]['c']:.2f}"] for h, f_ in fits.items()]) + "\n")
    out.append(figure(NAME, "Static band's area over Sneddon's vs ℓ/a, fits and asymptotes"))
    spread = max((max(r["area_ratio"] for r in rs) - min(r["area_ratio"] for r in rs), rs[0])
                 for rs in _points(res))
    over = {h: span([r["overshoot_over_ell"] for r in res["runs"] if r["h_over_ell"] == h])
            for h in s["h_over_ell"]}
    coarse = [sum(r["area_ratio"] for r in rs) / len(rs) for rs in _points(res)
              if rs[0]["ell_m"] == max(s["ells_m"])]
    out.append(
        f"**Reading.** At ℓ/a = {max(s['ells_m']) / a:.3f} the band holds {min(coarse):.3f}–"
        f"{max(coarse):.3f} of the sharp crack's fluid (the means): it reaches past the drawn "
        "tip (Γ_h by " + " and ".join(f"{v} ℓ at {_h(h)}" for h, v in over.items())
        + "); that excess falls with ℓ and leaves a band stiffer than the crack by "
        + " and ".join(f"D = {_d(fits[f'{h:g}'])} at {_h(h)}" for h in s["h_over_ell"])
        + ", a discretisation error at fixed h/ℓ that does not fall with ℓ. On one mesh the "
        f"ratio is uncertain by as much as the trend: the {len(meshes)} meshes differ by up to "
        f"{pct(spread[0], 1)} ({_h(spread[1]['h_over_ell'])}, ℓ = "
        f"{spread[1]['ell_m'] * 1e3:g} mm), and the KGD mesh alone gives D = "
        + " and ".join(f"{pct(res['fits_kgd_mesh'][f'{h:g}']['D'], 1)} at {_h(h)}"
                       for h in s["h_over_ell"])
        + f". For the {KGD} cracks: at the K vertex l ∝ E'^(2/3) at a given toughness and "
        "volume, so a band D too stiff (E' read as E'/(1 − D)) runs about (2/3) D long: "
        + " and ".join(f"{pct(2 / 3 * fits[f'{h:g}']['D'], 1)} at {_h(h)}"
                       for h in s["h_over_ell"])
        + ", to compare with the toughness-dominated (0.06 cP) runs' mean l error there.\n")
    out.append(measured(res))
    return "\n".join(out)
