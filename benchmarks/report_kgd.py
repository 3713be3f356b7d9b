"""Report sections of benchmarks/kgd.py (results/kgd.json), used by report.py."""

from __future__ import annotations

import numpy as np
from kgd import fluid_and_mesh
import _common as C
from report import figure, measured, missing, pct, table

NAME = "kgd"
SECTION = "[KGD](#fracture-kgd-hydraulic-fractures-from-one-well)"
TITLE = "## Fracture: KGD — hydraulic fractures from one well\n"
OPENING = ("well_aperture_0", "inlet_opening_reference")  # late_mean_error's columns
QUANTITIES = (("half_length", "l"), ("inlet_opening", "w(0)"), ("inlet_net_pressure", "p(0)"))


def _met(check: dict) -> str:
    return "yes" if check["passed"] else "**no**"


def current(res):
    """The results, or None if there are none or they predate this report (no LEFM check
    in their runs: written by an older benchmarks/kgd.py), so that they are rerun, not
    described by text that is not theirs."""
    if res is None or any("lefm" not in r for r in res["runs"]):
        return None
    return res


def _absent(res) -> str:
    """The text for no (current) results."""
    if res is None:
        return missing(NAME)
    return ("*Out of date:* the stored results (benchmarks/results/kgd.json) were written by "
            "an older benchmarks/kgd.py (before the caps default and the LEFM check); "
            "`.venv/bin/python benchmarks/kgd.py --jobs 2` (or `make bench`) rewrites them.\n")


def late_mean_error(run: dict, key: str = "half_length",
                    reference: str = "half_length_reference") -> float:
    """The signed mean relative error over the times the verification compares (its
    compared_from_s on: the second half)."""
    c = run["columns"]
    late = np.asarray(c["time"], dtype=float) >= run["compared_from_s"]
    return float(np.mean(np.asarray(c[key])[late] / np.asarray(c[reference])[late] - 1))


def _band_stiffness() -> str:
    """What benchmarks/band_compliance.py measured of the static band's stiffness, if it ran."""
    band = C.read_result("band_compliance")
    if band is None:
        return "(benchmarks/band_compliance.py measures the static band's stiffness: not run.) "
    d = {h: band["fits"][h] for h in ("1", "0.5")}
    return (
        "A static band on this half plane is stiffer than the sharp crack of its drawn length "
        f"by D = {100 * d['1']['D']:.1f} ± {100 * d['1']['D_standard_error']:.1f} % at h = ℓ "
        f"and {100 * d['0.5']['D']:.1f} ± {100 * d['0.5']['D_standard_error']:.1f} % at "
        "h = ℓ/2, what remains of the difference as ℓ → 0 at fixed h/ℓ (a discretisation "
        "error of the band; one mesh's value scatters by up to a few per cent with the mesh "
        "away from the band; [band compliance](#fracture-compliance-of-a-static-crack-band)): "
        f"at the K vertex l about {200 / 3 * d['1']['D']:.1f} % long at h = ℓ, "
        f"{200 / 3 * d['0.5']['D']:.1f} % at h = ℓ/2. So the K vertex's l within 3 % needs "
        "h ≤ ℓ/2. ")


def summary_rows(res) -> list[list[str]]:
    res = current(res)
    if res is None:
        return []
    rows = []
    for r in res["runs"]:
        for key, label in QUANTITIES:
            check = r["errors"].get(f"{key}_max_relative_error")
            if check is not None:
                rows.append([f"KGD {r['name']} (K_m = {r['K_m']:.2f}), {label}",
                             f"within {check['tolerance']:.0%} of {r['solution']} at K_eff",
                             pct(check["value"], 1), _met(check), SECTION])
        if r["regime"].startswith("toughness-dominated"):
            # the seed's three fluids are also the transition cases (l 5 %, w(0) 10 %)
            for key, label, tolerance in (("half_length", "l", 0.05),
                                          ("inlet_opening", "w(0)", 0.10)):
                value = r["max_relative_errors"][key]
                rows.append([f"KGD {r['name']} (K_m = {r['K_m']:.2f}), {label}, as a "
                             "transition case", f"within {tolerance:.0%} of {r['solution']} "
                             "at K_eff", pct(value, 1), "yes" if value < tolerance else "**no**",
                             SECTION])
    p = res.get("parallel")
    if p is not None:
        ok = p["difference_from_1_rank"] <= res["ranks_tolerance"]
        rows.append([f"KGD {res['runs'][0]['name']}: l(t) on 2 ranks against 1",
                     f"within {res['ranks_tolerance']:.0%}", f"{p['difference_from_1_rank']:.1e}",
                     "yes" if ok else "**no**", SECTION])
    return rows


def validation_section(res) -> str:
    out = [TITLE]
    if current(res) is None:
        return "\n".join(out) + _absent(res)
    out.append(
        f"**Set-up.** `{res['case']}` (the demo, `make demo`): one wing of a plane-strain "
        "fracture (the well on the symmetry line x = 0, its rate Q0/2; Q0 = 2e-7 m²/s is the "
        "total), E' = 56 GPa, K_IC = 1.70 MPa m^0.5, dry impermeable rock, an initial crack of "
        "0.05 m holding fluid at 3 MPa, 120 s; the seed's three fluids (`fluid.viscosity`), "
        "each on the demo's mesh (h = ℓ = 1 cm along the embedded crack line) and with ℓ and h "
        "halved (`damage.length_scale`, `domain.refinements`). **Reference:** the "
        "self-similar toughness–viscosity solution of K_m (`hfcoupled/analytical.py`), at the "
        "same fluid volume, with the phase-field crack's toughness on the mesh K_eff = K_IC "
        "sqrt(1 + 3h/(8ℓ)) (Bourdin, Francfort & Marigo 2008; the same on both meshes); "
        "errors are the largest over the second half of each run. l is Γ_h's extent along "
        "the crack line, continued to where d falls to d_c. **Tolerances** (issue #4): "
        "transition l 5 %, w(0) 10 %; K vertex (K_m ≥ 4) l 3 %, w(0) and p(0) 5 %.\n")
    rows = []
    for r in res["runs"]:
        e, n, lefm = r["max_relative_errors"], r.get("nominal_errors") or {}, r["lefm"]
        rows.append([r["name"], f"{r['K_m']:.2f} ({r['K_m_effective']:.2f})", r["regime"]]
                    + [pct(e[k], 1) for k, _ in QUANTITIES]
                    + [f"{100 * late_mean_error(r):+.1f} %"]
                    + [" / ".join(pct(n[k], 0) for k, _ in QUANTITIES) if n else "–",
                       f"{lefm['K_I_over_K_eff']:.3f}", f"{lefm['inlet_opening_over_sharp']:.3f}",
                       f"{r['mass_balance_error_max']:.0e}", str(r["steps"]),
                       f"{r['wall_s']:.0f}", "yes" if r["passed"] else "**no**"])
    out.append(table(["fluid, mesh", "K_m (K_eff)", "regime", "l", "w(0)", "p(0)",
                      "l, mean", "nominal K_IC: l / w / p", "K_I / K_eff", "w(0) / sharp",
                      "mass balance", "steps", "wall [s]", "passed"], rows) + "\n")
    out.append(
        "l, w(0), p(0): the largest relative errors over the second half (what the "
        "tolerances apply to); l, mean: the signed mean error of l there (the tip advances "
        "in bursts, so the largest error is a peak of that stick-slip); wall: each run's on "
        "one rank, two runs at a time on the two cores. "
        "The K_I and w(0) columns check the final state against LEFM with its own pressure "
        "(`lefm_check` in benchmarks/kgd.py, `crack_stress_intensity` and "
        "`crack_centre_opening` in hfcoupled/analytical.py): K_I = 2 sqrt(l/π) ∫ p(s) ds / "
        "sqrt(l² − s²), the stress intensity of the computed net pressure on a crack of the "
        "measured half-length l, which LEFM says the crack grows at (K_eff); and the computed "
        "w(0) over the opening of that sharp crack under that pressure.\n")
    p = res.get("parallel")
    if p is not None:
        out.append(f"On 2 ranks the {res['runs'][0]['name']} run's l(t) differs from the 1-rank "
                   f"run by at most {p['difference_from_1_rank']:.1e} over the second half "
                   f"(tolerance {res['ranks_tolerance']:.0%}); its errors there: "
                   + ", ".join(f"{label} {pct(p['max_relative_errors'][k], 1)}"
                               for k, label in QUANTITIES) + ".\n")
    out.append(figure(NAME, "KGD l, w(0), p(0) against the transition solution"))
    out.append(
        "**Reading.** The seed reports K_m = 1.44, 2.15, 13.77 for these fluids with Q0 the "
        "total rate; we compute 1.42, 2.13, 13.6 (with Q0 per wing they would be 19 % larger). "
        "Against the nominal K_IC the errors are larger where toughness matters: the "
        "phase-field crack on these meshes is tougher by sqrt(1 + 3h/(8ℓ)) = 1.17.\n")
    out.append(
        "**The domain.** The reference's plane is infinite. In the 2 m × 4 m half plane the "
        "demo had until git 62c1052 (free top and right sides) a static band of l = 0.35 m "
        "under a uniform pressure held 5.8 % more fluid than in 8 m × 16 m or 16 m × 32 m ones "
        "(far field 0.4 m; 1.6 % more in 4 m × 8 m); the demo's 8 m × 16 m half plane, with a "
        "far field of 0.8 m, is within 0.4 % of those (14.6k dofs instead of 12.3k; measured "
        "by hand). The larger plane took most of the error out of the viscous cracks' p(0) "
        "(500 cP, h = ℓ = 1 cm: 4.1 → 2.7 %; 100 cP: 4.8 → 1.7 %) but little out of their "
        "mean l (+4.8 → +3.9 %, +3.8 → +3.7 %; 500 cP at 5 mm +4.2 → +4.4 %; benchmarks/kgd.py "
        "at git 09b5e5c and a7adcd6, before the tips' fix below): the viscous cracks' excess "
        "length was not mainly the domain's.\n")
    lefm = [r["lefm"] for r in res["runs"]]
    k_lo, k_hi = (f(x["K_I_over_K_eff"] for x in lefm) for f in (min, max))
    w_lo, w_hi = (f(x["inlet_opening_over_sharp"] for x in lefm) for f in (min, max))
    out.append(
        "**The tip load against LEFM.** The fluid's volume and pressure count the band's cap "
        "ahead of each tip of Γ_h, where d falls from d_c to 0 (`fracture.tip_load = "
        "\"caps\"`, the default), as the variational formulation's opening volume −∫ u·∇d "
        "and pressure work do (Bourdin, Chukwudozie & Yoshioka 2012; hfcoupled/fracture.py, "
        f"\"Caps\"). The cracks above grow at K_I = {k_lo:.3f}–{k_hi:.3f} K_eff, in every "
        "regime and on both meshes. Ending the load and the stored volume at Γ_h's tip "
        "vertices (`\"faces\"`, the default until this version) they grew at 1.24 K_eff "
        "(500 cP) and 1.16 K_eff (0.06 cP) over 40 s on the demo's mesh (measured by hand, "
        "git 3fb39d9): the pressure's missing work on the caps was made up by a higher "
        "pressure, and the 500 cP run met the reference over 40 s (l 3.6 %) only by a "
        "cancellation of that excess against the error below.\n")
    fluids = {}
    for r in res["runs"]:
        fluids.setdefault(fluid_and_mesh(r["name"])[0], []).append(r)
    pairs = "; ".join(
        f"{fluid} " + " → ".join(" / ".join(pct(r["max_relative_errors"][k], 1)
                                           for k, _ in QUANTITIES) for r in runs)
        for fluid, runs in fluids.items())
    means = "; ".join(f"{fluid} " + " → ".join(f"{100 * late_mean_error(r):+.1f} %"
                                               for r in runs)
                      for fluid, runs in fluids.items())
    resolutions = " → ".join(fluid_and_mesh(r["name"])[1] for r in next(iter(fluids.values())))
    out.append(
        "**Resolution.** From "
        f"{resolutions} (l/ℓ doubled; largest errors of l / w(0) / p(0)): {pairs}. The mean "
        f"error of l over the second half: {means}. The inlet opening is "
        f"{1 - w_hi:.1%}–{1 - w_lo:.1%} below a sharp crack's of the same l and pressure "
        "(the w(0) / sharp column): the band is a little stiffer than the crack it stands "
        "for, which accounts for part of the low w(0) everywhere.\n")
    suction = "; ".join(
        f"{r['name']}: {r['tip_suction']['K_I_over_K_eff']['l']:.3f} / "
        f"{r['tip_suction']['K_I_over_K_eff']['2l']:.3f} "
        f"(d ln l / d ln K' = {r['tip_suction']['length_sensitivity']:.2f})"
        for r in res["runs"])
    implied = ", ".join(
        f"{-100 * x['length_sensitivity'] * (x['K_I_over_K_eff']['l'] - 1):+.1f} %"
        for x in (r["tip_suction"] for r in res["runs"]))
    demo = res["runs"][0]
    viscous = [r for r in res["runs"] if r["regime"].startswith("toughness-viscosity")]
    v_lo, v_hi = (f(late_mean_error(r) for r in viscous) for f in (min, max))
    out.append(
        "**The viscous cracks' excess length (found: the flow at the tips; about 1 % still "
        "open).** The cracks grow at K_eff (the K_I column). Until git a4d4fed the viscous "
        "cracks ran long by +3.3 to +4.4 % on average over the second half (git a7adcd6, the "
        "same plane and meshes: 500 cP, h = ℓ = 1 cm, l 5.6 %, w(0) 5.3 %, p(0) 2.7 % at most, "
        "77 steps, 3 cut-backs), and the excess fell only slowly with ℓ and with Δt: the demo "
        "with Δt_max = 1 s and Δt₁ = 0.5 s instead of 2 s and 1 s (backward Euler) gave l / "
        "w(0) / p(0) 5.2 / 4.9 / 3.6 % instead of 5.8 / 5.5 / 4.1 %, and BDF2 (`time.scheme = "
        "\"bdf2\"`) 5.1 / 5.0 / 3.9 % (the 2 m × 4 m plane; measured by hand, git 6940903): "
        "the time discretisation's share is about half a point. Nor was it the band's "
        "discretisation across its width: h = ℓ/2 at ℓ = 1 cm gave l 5.1 %, l +4.4 % on "
        "average against 5.8 %, +4.8 % at h = ℓ (500 cP, the 2 m × 4 m plane; by hand, git "
        "37175ac). The computed opening was a nearly uniform fraction of the reference's at "
        "the same x/l, 0.945–0.96 of it from the inlet to 0.85 l: the crack had the "
        "reference's volume, but was longer and thinner. The reference's net pressure drops "
        "to suction within the last per cent of l, which a band cannot carry over its tip "
        "region, about 2ℓ: the reference's own pressure with its last ℓ (2ℓ) held at its value "
        f"at l − ℓ (l − 2ℓ) gives K_I / K_eff = {suction} (`tip_suction` in "
        "benchmarks/kgd.py, at each run's final t_eff), but read as a toughness deficit "
        "(−sensitivity × excess over ℓ) it would lengthen the cracks by only "
        f"{implied} (the table's order). It was the flow: the band's tip vertex kept an "
        "aperture (8 µm against 56 µm at the well, 500 cP, h = ℓ = 1 cm), the fluid got "
        "through the last edge too easily and the tip's net pressure stayed at +0.45 MPa "
        "where the reference's falls to a suction. Since git a4d4fed (the table's runs) the "
        "flow takes the aperture at the tips as 0 (hfcoupled/lubrication.py): the demo's l / "
        "w(0) / p(0) fell to "
        + " / ".join(pct(demo["max_relative_errors"][k], 1) for k, _ in QUANTITIES)
        + f" at most, l {100 * late_mean_error(demo):+.1f} % on average, "
        f"{demo['steps']} steps and {int(sum(demo['columns']['cutbacks']))} cut-backs; the "
        f"viscous runs' mean excess is {100 * v_lo:+.1f} to {100 * v_hi:+.1f} %. Part of it is "
        "the band's stiffness (below, the toughness-dominated crack): against a reference at "
        "K_eff with E' 5 % higher the demo's run is l +0.8 %, w(0) −1.9 %, p(0) −2.0 % on "
        "average (a fit by hand, git a4d4fed). The water run did not change (its pressure is "
        "uniform).\n")
    tough = [r for r in res["runs"] if r["regime"].startswith("toughness-dominated")]
    if tough:
        implied_k = "; ".join(
            f"{r['name']}: l {100 * late_mean_error(r):+.1f} %, w(0) "
            f"{100 * late_mean_error(r, *OPENING):+.1f} %, p(0) "
            f"{100 * late_mean_error(r, 'well_pressure_0', 'inlet_net_pressure_reference'):+.1f} "
            "% on average (estimate "
            f"{100 * ((1 / r['lefm']['inlet_opening_over_sharp']) ** (2 / 3) - 1):+.1f}, "
            f"{100 * (r['lefm']['inlet_opening_over_sharp'] ** (2 / 3) - 1):+.1f}, "
            f"{100 * (r['lefm']['inlet_opening_over_sharp'] ** (1 / 3) - 1):+.1f} %)"
            for r in tough)
        out.append(
            "**The toughness-dominated crack (l 3 %: met at h = ℓ/2, not at h = ℓ).** The K vertex's l ∝ E'^(2/3), "
            "w ∝ E'^(−2/3), p ∝ E'^(−1/3) at a given toughness, and the band at h = ℓ is "
            "stiffer than the crack it stands for: read as an E' raised by the inverse of the "
            "w(0) / sharp column, that stiffness accounts for most of the runs' mean errors: "
            f"{implied_k}. "
            + _band_stiffness() +
            "Two runs before this table, by hand: the default leakoff.model = \"coupled\" let "
            "water leak into the 1e-20 m² matrix (λ_L = 2k/(μ b), 8300 times the 500 cP "
            "fluid's; 9–12 % of the injected fluid by the end), which is why case.benchmark "
            "= \"kgd\" refuses it (git e95eb7e); and with h = ℓ/2 (ℓ = 2 cm, h = 1 cm, the "
            "refinement 6 cm wide; git a7adcd6) the crack followed the K vertex on average "
            "(l +0.05 %, w(0) −1.6 %, p(0) +0.04 % over the second half, K_I 0.995 K_eff at "
            "the end), but its tip stuck: for 8 s at l = 0.32 m (t = 100–108 s) the pressure "
            "rose to +10.3 % and l fell 5.2 % behind until the band broke through 2 cm (ℓ) in "
            "one step, so its largest errors, l 5.2 %, w(0) 3.7 %, p(0) 10.3 %, failed l 3 % "
            "and p(0) 5 % (70 steps, 1062 s); smaller sticks reached l −2.8 %, p(0) +9.1 %. "
            "Every stick began with a step in which Γ_h and l moved back by about 3 mm; "
            "keeping the tips from moving back did not change it (by hand, git a4d4fed), nor "
            "did a staggered tolerance of 1e-5 instead of 1e-4 (the same run to 4 digits: the "
            "stalled damage is a fixed point of the iterations, not a premature stop). The "
            "sticks belong to the mesh: the same case with h = 9.9 mm (another unstructured "
            "mesh of the band, h/ℓ = 0.495) has none of them and meets the K vertex: l 1.8 %, "
            "w(0) 3.2 %, p(0) 3.8 % at most, l +0.2 %, p(0) −0.1 % on average (66 steps; by "
            "hand, git f001ddc). The sticks were Γ_h's, not the band's: a spur left by the old tip "
            "beside the new one, or a kink at the tip, read the tip's aperture at ~0 and kept "
            "the fluid from it; both are mended (git 84b0345, ea3b1a6; the [KGD K vertex]"
            "(#fracture-kgd-k-vertex-at-h--ℓ2-on-four-meshes) section), and "
            "benchmarks/kgd_toughness.py, which runs the case on four meshes of the band and "
            "judges each, now meets the K vertex on all four.\n")
    out.append(
        "Not verified yet: the M vertex and the power-law M vertex. In the M vertex the inlet "
        "net pressure over the AT1 strength σ_c = sqrt(3 G_c E/(8ℓ)) is p(0)/σ_c = "
        "(2.3/K_m) sqrt(ℓ/l) (ν = 0.25; from the vertex solution, p(0) sqrt(l) = 0.43 K'/K_m), above 1 "
        "unless l/ℓ > (2.3/K_m)²: 30 at K_m = 0.42; and the injection into a thin initial "
        "crack raises it higher still. Two trials (K_IC = 0.5 MPa m^0.5, ℓ = h = 5 mm, σ_c = "
        "4.2 MPa; initial cracks of 0.05 m at 1 MPa and of 0.15 m at 0.75 MPa) reached 8.4 and "
        "5.0 MPa at the well in their first steps, and their staggered iterations did not "
        "converge at breakdown (max |Δd| 0.1 and 0.06 after 200 iterations). At h = ℓ = 1 cm "
        "(σ_c = 3.06 MPa; by hand, git 8e02ce8): a 0.6 m crack at rest, inflated by the "
        "injection (it holds the fluid of the vertex at 0.22 m), damaged the band's flanks "
        "3–4.6 ℓ off its line under the pressure front (p(0) 0.8–0.9 σ_c) until its staggered "
        "iterations failed at t ≈ 45 s; started instead from the vertex's own state at "
        "l0 = 100 ℓ (fracture.initial_pressure_profile) it breaks down at once: the vertex's "
        "suction zone is the last 5 % of l (its pressure crosses zero at ξ = 0.950), inside "
        "the band's reach, and the profile with its suction cut off at −3 to 0 MPa has a "
        "stress intensity of 1.7–2.6 K_eff. An M-vertex benchmark needs l/ℓ of about 200–500 "
        "(a suction zone of 10–25 ℓ, p(0)/σ_c = 0.39–0.25). A trial so (by hand, git "
        "f635ea8): K_IC = 1.70 MPa m^0.5, 500 cP, Q0 = 2.7e-5 m²/s (K_m = 0.42, 0.49 at "
        "K_eff; σ_c = 10.1 MPa), h = ℓ = 1 cm, a 64 m × 128 m half plane (67k dofs), an "
        "initial crack of 2 m (l/ℓ = 200) holding the vertex's own pressure at that length "
        "(its suction included, sampled at Γ_h's vertices), scaled by 0.56 so that its stress "
        "intensity is 0.9 K_eff (unscaled it is 1.62 K_eff: the suction's singular part is "
        "lost between the vertices), starts smoothly: over the first 9 s the well pressure "
        "rose from 2.2 to 3.7 MPa (0.37 σ_c; the vertex's at the same fluid volume, 4.4 MPa) "
        "and the crack crept from 2.013 to 2.035 m while its volume caught up with the "
        "vertex's at 2 m; but at t ≈ 10.7 s the (u, p_m, p_f) Newton stopped converging "
        "(50 iterations; the full-step Newton's residual rises and falls by an order of "
        "magnitude before its quadratic convergence even in the steps that pass) and each "
        "step took 1–10 min on one core: not run further. Where it fails (by hand, git "
        "e435b0f, the residual split by field at each iteration): the residual sits in the "
        "displacement rows of the band's tip, within 1 cm of it, where the vertex's suction "
        "(−2 to −4 MPa at Γ_h's last vertices) pulls the faces together; the fracture-"
        "pressure rows are converged to 1e-4 of them, and in the struggling solves the largest "
        "Newton update is a tip node's (6 µm against a median of 3e-11 m). Along the failing "
        "full step ‖R_u‖ falls from 2.1e4 to 1.9e4 at 1e-3 of it, then rises linearly to "
        "7.6e6: cells the Newton saw in tension end in compression. With d fixed the "
        "displacement rows "
        "are nonlinear only through the split, so the Newton cycles on its kink: the band's "
        "volumetric stiffness switches between (1 + γ*) K in compression and k_res K in "
        "tension as the tip cells' tr ε changes sign. Tried, none enough: PETSc's critical-"
        "point (cp) line search and the trust-region Newton (newtontr) fail the same solves "
        "as full steps (50 iterations); a critical-point step on the displacement rows alone "
        "(the root of δ_u·R_u along the Newton step) cut the first steps' Newton iterations "
        "from 84 and 92 to 32 and 23 but cycled (period 4) in a later solve whose "
        "displacement rows had converged; k_res = 1e-4 instead of 1e-6 passed the failing "
        "step (55 iterations; the next, with a failed 50-iteration solve among its staggered "
        "ones, was not waited for), but the residual stiffness it leaves in "
        "the band raised the well pressure by 4 % (3.85 against 3.70 MPa at t = 9.3 s), too "
        "much for a verification. Nor did a kink 3.4 times smaller (compressive strength 1.2 "
        "T: γ* = 0.05 instead of 2.56; the same steps, and step 12 fails alike), and a "
        "smoothed bracket (sqrt(x² + δ²), δ = 1e-5), the hybrid formulation (isotropic "
        "degradation of the stress, the split in the driving force only) and tip_load = "
        "\"faces\" each failed already at the initial state. "
        "Two ways around the kink rather than through it (by hand, git 5cf0460 with the "
        "damage solve's tolerance fixed, below; not committed): no split at all (ψ⁺ = ψ: the "
        "broken band has no stiffness left in compression either, like LEFM's crack) runs "
        "steps 1–7 with 12–48 Newton iterations per step (27–136 with the split; well "
        "pressure 3.68 against 3.58 MPa at t = 4.7 s), but at step 8 its staggered iterations do not "
        "converge (max |Δd| 0.45 after 200); and the hybrid formulation with its driving "
        "force ψ⁺ clipped at 0 (the star-convex ψ⁺ is negative under volumetric compression, "
        "which makes d's energy concave: that was the earlier damage-solve failure, residual "
        "6.0) gets through the damage solves, but its staggered iterations cycle at the "
        "initial state (period 2: d 0.95 ↔ 0.99 at a few dofs on the band's flanks, 1.3 cm "
        "off its line at x = 0.55 and 0.60 m; relaxation 0.5 damps but does not end it). No "
        "split is also worse for the K vertex: the water case of benchmarks/kgd_toughness.py "
        "at h = 1 cm without it stalls at l = 0.22 m for 20 s and misses l by 11 %, w(0) by "
        "14 %, p(0) by 24 %. These trials found a defect, now fixed: the damage solve's "
        "absolute tolerance was a fixed 1e-10 J/m, below the rounding floor of its residual "
        "on meshes with large far-field cells (4e-10 J/m on this one's 6.4 m cells, 1.2e-6 "
        "J/m on 1 km cells), so a nearly converged damage solve ran to its 50-iteration "
        "limit; it is now 1e-13 of the norm of the residual's scale (hfcoupled/damage.py, "
        "tests/test_damage.py). "
        "A way through the kink that keeps the split: solver.split_active_set (by hand) "
        "freezes each cell's tension/compression state within a Newton solve, so that the "
        "stress is linear in u for a fixed d, updates the states from the solution and solves "
        "again until none switches (a cell that switches 3 times within a solve is held in "
        "tension, open). On the trial it reproduces steps 0–11 (well pressure 3.701 against "
        "3.696 MPa at t = 9.3 s, 0.15 % higher: the cell or two held open; 14–157 Newton "
        "iterations per step), and at step 12 its Newton solves converge, but after 16 min "
        "the damage solve fails (bound-constrained Newton, 50 iterations, residual 22). "
        "Likely why: the band's cells the suction compresses have ψ⁺ = −γ* K/2 tr² ε + G |dev "
        "ε|² < 0 (γ* = 2.56 here), which makes the energy in d concave there. With that ψ⁺ "
        "clipped at 0 (not committed) the damage solves of step 12 pass, but after 40 min a "
        "Newton solve's LU factorisation fails (MUMPS, DIVERGED_PCSETUP_FAILED, residual "
        "4.4e6); that was not followed further. "
        "Followed (by hand, git 26e0a43 with ψ⁺ clipped, restarted from the step-11 "
        "checkpoint: `hfcoupled run --restart`): that failure is MUMPS's INFOG(1) = −9, its "
        "analysis's workspace estimate 1.2 M entries short of what the pivoting of the "
        "step's Jacobian needed; coupling now solves again with ICNTL(14) doubled on a new "
        "solver (tests/test_hydraulic.py, on a matrix that needs 80 %), but step 12 still "
        "failed, after about 20 min each at Δt = 1.43 s and, with time.dt_max = 0.65 s, at "
        "0.65 s: a later factorisation ended in MUMPS error −3 (a solve with no "
        "factorisation). Why (git 16ba139): PETSc skips the numeric factorisation of a MUMPS "
        "factor whose last one failed until it is analysed again, and the next line search "
        "reused it, so every later solve failed; the monolithic, Biot and damage solves now "
        "drop a failed factorisation (damage.forget_failed_factorisation; tests/"
        "test_hydraulic.py: a SNES whose Jacobian was singular once fails its next solve "
        "without it). And since git addbd68 damage is driven by ⟨ψ⁺⟩₊ (tests/test_damage.py). "
        "The trial rerun so (by hand, 1 rank, git 16ba139 with the clip; the case is the one "
        "above, now benchmarks/cases/m_vertex_trial.toml, its 83k dofs on a 64 m × 128 m half plane with the band refined to x = 4.2 m): "
        "steps 0–11 as before (well pressure 3.707 MPa at t = 9.27 s; 27–204 Newton "
        "iterations and 5–32 staggered iterations per step, 1–4 min each on one core beside "
        "another job), step 12 failed at Δt = 1.43 s (line search, residual 2.4e4) and passed "
        "at 0.71 s after 596 Newton and 102 staggered iterations (about 20 min), and step 13 "
        "failed at 0.71 s (50 iterations, residual 7.2e4). Its Newton residual split by field "
        "(by hand, restarted from the step-12 checkpoint on 2 ranks with a SNES monitor): the "
        "displacement rows converge in one iteration (3e-7, linear with the split's states "
        "frozen); what does not converge are Γ_h's last two or three vertices' fracture-"
        "pressure rows, within 3 cm of the tip: their pressure moves by 1e7 to 1.3e8 Pa per "
        "iteration (from −4 to +30 and −127 MPa), their apertures turn negative (down to −1e-4 "
        "m) and back, and the residual wanders between 2e4 and 7e10. Those vertices hold the "
        "suction, their apertures are 1e-5 m against 4e-4 m at the well, and the tip edge "
        "conducts almost nothing (the tips' aperture is taken as 0 in the mobility, w_0 = "
        "1e-7 m), so their pressure is set by their fluid volume alone: a stiff, nearly "
        "isolated volume constraint through the band's compliance, on which the full Newton "
        "step overshoots. Later in the same step, after Γ_h grew, converged solves had a vertex "
        "within 2 cm of the tip at +7 to +8 MPa against 3.7 MPa at the well (not explained). "
        "Bounding the update does not help "
        "(by hand: the Newton step scaled so that no vertex's p_f moves by more than half the "
        "largest |p_f|, a line-search pre-check, from the same checkpoint): the tip's "
        "pressures still reached 27–68 MPa within step 13, its apertures turned negative "
        "again, and six Newton solves ran to their limit, the last stagnating with Newton "
        "directions of 5e12 Pa at the tip (a nearly singular Jacobian there), scaled to "
        "nothing; not committed. Not tried: a fluid lag (p_f bounded below, the tip's "
        "unfilled part at that bound), which is what a real fracture has there. "
        "Carter leak-off has its own section below.\n")
    out.append(measured(res))
    return "\n".join(out)


def performance_section(res) -> str:
    out = ["## KGD demo: run time and cost split\n"]
    if current(res) is None:
        return "\n".join(out) + _absent(res)
    rows = []
    for r in [res["runs"][0]] + ([res["parallel"]] if res.get("parallel") else []):
        c = r["columns"]
        split = r.get("split_s") or {}
        newton = split.get("mechanics_solve_s", 0.0)
        assembly = (split.get("fracture_residual_assembly_s", 0.0)
                    + split.get("fracture_jacobian_assembly_s", 0.0))
        operators = split.get("fracture_operators_s", 0.0)
        rest = r["wall_s"] - newton - split.get("damage_solve_s", 0.0) \
            - split.get("fracture_extraction_s", 0.0)
        share = lambda x: f"{x:.0f} s ({x / r['wall_s']:.0%})"  # noqa: E731
        rows.append([f"{r['ranks']}", f"{r['dofs']}", f"{r['wall_s']:.0f}", str(r["steps"]),
                     str(int(sum(c["newton_iterations"]))),
                     str(int(sum(c["staggered_iterations"]))),
                     share(assembly), share(operators),
                     share(max(newton - assembly - operators, 0.0)),
                     share(split.get("damage_solve_s", 0.0)),
                     share(split.get("fracture_extraction_s", 0.0)), share(max(rest, 0.0))])
    out.append(
        f"`{res['case']}` ({res['runs'][0]['name']}), MUMPS LU (`solver.fracture_linear = "
        "\"mumps\"`, the default). The (u, p_m, p_f) Newton's time is split into the residual "
        "and Jacobian assembly, the aperture operator and load built for each solve, and the "
        "rest (the LU factorisations and solves, and SNES); the damage minimisations and "
        "the extraction and rebuild of Γ_h are outside it; the remainder is output, "
        "records and set-up (rank 0's clocks). Each run shared the machine's two cores with "
        "another (the 1-rank run with another benchmark run, the 2-rank run with nothing "
        "else). The 2-rank run is not faster on this 14.6k-dof mesh; its aperture operator, "
        "rebuilt for each solve, takes longer than on one rank (not investigated). Before the "
        "tips' aperture "
        "was set to 0 in the flow (git a4d4fed) the demo took 579 s on one rank, 77 steps, 2585 "
        "Newton and 1206 staggered iterations, 3 cut-backs (by hand from benchmarks/kgd.py's "
        "run, git a7adcd6).\n")
    out.append(table(["ranks", "dofs", "wall [s]", "steps", "Newton its", "staggered its",
                      "assembly", "aperture operator", "linear solve + rest of Newton",
                      "damage", "extraction", "other"], rows) + "\n")
    out.append(measured(res))
    return "\n".join(out)
