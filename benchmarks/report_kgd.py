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
        "**The M vertex on a free path.** The M vertex and the power-law M vertex are "
        "verified with the crack's path prescribed by a weak band, in "
        "[KGD M vertices](#fracture-kgd-m-vertices-in-a-weak-band); on a free path they are "
        "not, for the reasons the trials below found. Why a damage band finds it hard: in the M vertex the inlet net pressure over the AT1 strength σ_c = "
        "sqrt(3 G_c E/(8ℓ)) is p(0)/σ_c = (2.3/K_m) sqrt(ℓ/l) (ν = 0.25; from the vertex "
        "solution, p(0) sqrt(l) = 0.43 K'/K_m), above 1 unless l/ℓ > (2.3/K_m)², 30 at "
        "K_m = 0.42, and the vertex's suction zone (its pressure crosses zero at ξ = 0.950) "
        "must lie well outside the band's reach of a few ℓ: an M-vertex run needs l/ℓ of "
        "about 200–500 (a suction zone of 10–25 ℓ, p(0)/σ_c = 0.39–0.25). The trial so "
        "(benchmarks/cases/m_vertex_trial.toml: K_IC = 1.70 MPa m^0.5, 500 cP, Q0 = 2.7e-5 "
        "m²/s total, K_m = 0.42 and 0.49 at K_eff, σ_c = 10.1 MPa, h = ℓ = 1 cm, 83k dofs on "
        "a 64 m × 128 m half plane, an initial crack of 2 m holding the vertex's own "
        "pressure × 0.56, solver.split_active_set) starts smoothly (the well pressure rises "
        "from 2.2 to 3.7 MPa over 9 s while the crack's volume catches up with the vertex's) "
        "and then fails where the crack starts to run, at t ≈ 10–11 s: the fracture "
        "pressure of Γ_h's last two or three vertices, which hold the suction (apertures "
        "1e-5 m against 4e-4 m at the well, a tip edge that conducts almost nothing), is "
        "set by a stiff, nearly isolated volume constraint on which the Newton overshoots "
        "by 1e7–1e8 Pa per iteration, with apertures turning negative and back. Each step "
        "costs 1–20 min on one core (16–102 staggered iterations), and some 60 steps would be "
        "needed. The one-pass staggering got through that, and then the crack branched at "
        "its tip; in a weak band it stays on its line. The trials, in order (all by hand, "
        "none committed unless said):\n\n"
        "- *Small l/ℓ.* K_IC = 0.5 MPa m^0.5, ℓ = h = 5 mm (σ_c = 4.2 MPa), initial cracks "
        "of 0.05 m at 1 MPa and 0.15 m at 0.75 MPa: 8.4 and 5.0 MPa at the well in the first "
        "steps, staggered iterations not converged at breakdown (max |Δd| 0.1 and 0.06 after "
        "200). At h = ℓ = 1 cm (σ_c = 3.06 MPa; git 8e02ce8) a 0.6 m crack at rest, inflated "
        "by the injection, damaged the band's flanks 3–4.6 ℓ off its line under the pressure "
        "front (p(0) 0.8–0.9 σ_c) until its staggered iterations failed at t ≈ 45 s; "
        "started from the vertex's own state at l0 = 100 ℓ "
        "(fracture.initial_pressure_profile) it breaks down at once (the profile with its "
        "suction cut off at −3 to 0 MPa has a stress intensity of 1.7–2.6 K_eff).\n"
        "- *The trial at l/ℓ = 200* (git f635ea8; 67k dofs then): the vertex's pressure "
        "at 2 m, its suction sampled at Γ_h's vertices, scaled by 0.56 to a stress intensity "
        "of 0.9 K_eff (unscaled 1.62 K_eff: the suction's singular part is lost between the "
        "vertices). Over the first 9 s the well pressure rose from 2.2 to 3.7 MPa (0.37 σ_c; "
        "the vertex's at the same fluid volume 4.4 MPa), the crack crept from 2.013 to 2.035 "
        "m; at t ≈ 10.7 s the (u, p_m, p_f) Newton stopped converging (50 iterations).\n"
        "- *The split's kink* (git e435b0f, residual split by field): there the residual "
        "sat in the displacement rows within 1 cm of the band's tip, where the suction "
        "(−2 to −4 MPa) pulls the faces together: the band's volumetric stiffness switches "
        "between (1 + γ*) K in compression and k_res K in tension as the tip cells' tr ε "
        "changes sign, and the Newton cycles on that kink (‖R_u‖ along a failing full step "
        "falls from 2.1e4 to 1.9e4, then rises to 7.6e6). Not enough: PETSc's cp line search "
        "and newtontr (the same failures); a critical-point step on the displacement rows "
        "(84 and 92 Newton iterations cut to 32 and 23, then a period-4 cycle); k_res = 1e-4 "
        "(passes the step, but the well pressure rises 4 %: 3.85 against 3.70 MPa at t = 9.3 "
        "s); a kink 3.4 times smaller (compressive strength 1.2 T, γ* = 0.05); a smoothed "
        "bracket sqrt(x² + δ²), the hybrid formulation and tip_load = \"faces\" (each fails at "
        "the initial state). Around the kink (git 5cf0460): no split (ψ⁺ = ψ) runs steps 1–7 "
        "with 12–48 Newton iterations, but its staggered iterations do not converge at step 8 "
        "(max |Δd| 0.45 after 200), and it is worse for the K vertex (the water case of "
        "benchmarks/kgd_toughness.py at h = 1 cm stalls at l = 0.22 m for 20 s: l 11 %, "
        "w(0) 14 %, p(0) 24 % off); the hybrid formulation with ψ⁺ clipped at 0 cycles "
        "(period 2, d 0.95 ↔ 0.99 on the band's flanks; relaxation 0.5 damps but does not "
        "end it). Through the kink: solver.split_active_set (committed) freezes each cell's "
        "tension/compression state within a Newton solve (the stress is then linear in u "
        "for a fixed d) and solves again until none switches; it reproduces steps 0–11 (well "
        "pressure 3.701 against 3.696 MPa at t = 9.3 s) and its Newton solves converge at "
        "step 12.\n"
        "- *Defects found and mended on the way* (each with a test): the damage solve's "
        "absolute tolerance, a fixed 1e-10 J/m below the rounding floor of its residual on "
        "large far-field cells, is now 1e-13 of the residual's scale (hfcoupled/damage.py); "
        "the star-convex ψ⁺ is negative under a volumetric compression, which made d's "
        "energy concave (the damage solve failed at step 12: residual 22), and damage is now "
        "driven by ⟨ψ⁺⟩₊ (git addbd68); a MUMPS factorisation short of workspace "
        "(INFOG(1) = −9) is repeated with ICNTL(14) doubled, and a failed factorisation is "
        "dropped, since PETSc skips the numeric factorisation of a factor whose last one "
        "failed and every later solve then failed with MUMPS −3 (git 16ba139, "
        "damage.forget_failed_factorisation).\n"
        "- *Where it fails now* (git 16ba139 with the clip, 1 rank, 83k dofs): steps 0–11 "
        "(well pressure 3.707 MPa at t = 9.27 s; 27–204 Newton and 5–32 staggered "
        "iterations per step, 1–4 min each), step 12 fails at Δt = 1.43 s (line search) and "
        "passes at 0.71 s after 596 Newton and 102 staggered iterations (about 20 min), step "
        "13 fails at 0.71 s. Split by field (restarted from the step-12 checkpoint on 2 "
        "ranks; `solver.monitor = true` prints it now): the displacement rows converge in one "
        "iteration (3e-7); Γ_h's last two or three vertices' fracture-pressure rows, within "
        "3 cm of the tip, do not: their pressure moves by 1e7–1.3e8 Pa per iteration (−4 → "
        "+30 → −127 MPa), their apertures turn negative (down to −1e-4 m) and back, the "
        "residual wanders between 2e4 and 7e10. Later in the step, after Γ_h grew, converged "
        "solves had a vertex within 2 cm of the tip at +7 to +8 MPa against 3.7 MPa at the "
        "well (not explained).\n"
        "- *Bounding the pressure.* The Newton update capped so that no vertex's p_f moves "
        "by more than half the largest |p_f| (a line-search pre-check): tip pressures of "
        "27–68 MPa within step 13, apertures negative again, six Newton solves at their "
        "limit, the last with Newton directions of 5e12 Pa at the tip (a nearly singular "
        "Jacobian there). A fluid lag, p_f ≥ p_cav − σ_0 = −20 MPa (PETSc's bound-"
        "constrained Newton vinewtonrsls on the p_f rows, with the default convergence test "
        "restored: the VI's own has no step criterion and ran solves that start at their "
        "rounding floor to the iteration limit; git 4cb92a5 + a patch): the tip vertex sits "
        "at the bound in some solves, but step 13 ran 300 staggered solves in 20 min and "
        "then diverged the other way, a vertex 1 cm behind the tip at +200 MPa and residuals "
        "up to 1.4e10 with five negative apertures. So the overshoot is not the suction's "
        "alone, and a lower bound does not tame it.\n"
        "- *A conducting tip edge.* With the tip edge's mobility that of its inner vertex "
        "(not tapered to 0 at the tip; git 6546ade + a one-line patch, from the same "
        "checkpoint, 1 rank): the Newton solves of step 13 converge, 1–2 iterations in 309 "
        "of 381 and at most 21, so the isolated tip vertex was what the Newton stumbled on; "
        "but the staggered iterations do not: step 13 failed at Δt = 0.71 s after 811 "
        "solves (about 35 min), in the end by a Newton line search (residual 3.4e4); in its "
        "first 381 solves each damage update left a displacement residual of 5e6 (median, up to "
        "2e9) for the next solve, and the converged solves' largest-residual vertex, near "
        "the tip, swung between −18 and +47 MPa (3.7 MPa at the well): fluid trapped at the "
        "tip, squeezed and pulled as the band's tip changes between the iterations. So "
        "the next blocker is the alternation of d with a viscous, nearly incompressible "
        "tip, not the Newton.\n"
        "- *One pass.* With damage.staggering = 'one_pass' (git 98b0458: one damage solve "
        "per step, then the (u, p_m, p_f) solve again on the new d), from the same "
        "checkpoint at Δt <= 0.5 s, 1 rank: no step fails any more, 10–40 Newton iterations "
        "and 15–30 s per step, to t = 37 s. But the crack leaves the vertex: l +16 % at "
        "t = 16 s and +19 % at 37 s (at the same fluid volume), because from t ≈ 14 s its tip "
        "branches. Γ_h forks at x = 2.06 m and its branches climb to 5ℓ off the line within "
        "a second; their vertices share the band's opening, read apertures of ~0 and hold "
        "−1 to −13 MPa, so the fluid's front stays behind (w ≈ 0 from x ≈ 2.05 m to the "
        "band's tip at 2.44 m at t = 26.5 s), the band widens (in the confined variant below "
        "d = 1 at 3ℓ off the line by t = 37 s) and by t = 37 s Γ_h has 3.45 m of edges for l = 2.81 m. Δt = 0.25 s gives the "
        "same (l within 0.3 % at t = 13 s): not the splitting error. The split's "
        "tension/compression state taken from a total strain confined at 20 MPa (a hack: "
        "in-situ stress is refused with lubrication) halved the early error (+7 % at "
        "t = 28 s), but the tip branched the same way (+9.5 % at 41 s). A static band under "
        "a uniform suction of up to 1.1 σ_c (the Sneddon demo with damage.crack_pressure < 0) "
        "does not break. So the blocker was the crack's path: the suction behind the tip "
        "pulls the faces together and stretches the rock along them, a tensile stress "
        "parallel to the crack that makes a straight path unstable (Cotterell & Rice 1980), "
        "while the KGD solutions assume a straight crack.\n"
        "- *In a weak band.* The path prescribed by a band of a quarter of the rock's G_c on "
        "the crack's line (K_IC = 1.70 MPa m^0.5 in it, twice that around it): the crack "
        "stays on its line, and this is the benchmark of the next section, "
        "[KGD M vertices](#fracture-kgd-m-vertices-in-a-weak-band).\n\n"
        "Carter leak-off has its own section below.\n")
    out.append(measured(res))
    return "\n".join(out)
