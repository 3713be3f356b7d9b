"""Report sections of benchmarks/kgd.py (results/kgd.json), used by report.py."""

from __future__ import annotations

import numpy as np
from kgd import fluid_and_mesh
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
        "**The domain.** The reference's plane is infinite. The table's runs (its git below) "
        "had a 2 m × 4 m half plane (free top and right sides), in which a static band of "
        "l = 0.35 m under a uniform pressure held 5.8 % more fluid than in 8 m × 16 m or "
        "16 m × 32 m ones (far field 0.4 m; 1.6 % more in 4 m × 8 m); since git 62c1052 the "
        "demo's half plane is 8 m × 16 m with a far field of 0.8 m, within 0.4 % of those "
        "(14.6k dofs instead of 12.3k; measured by hand). Rerun so (git a7adcd6, by hand from "
        "benchmarks/kgd.py's runs; the table is not rewritten yet): "
        "500 cP, h = ℓ = 1 cm: l 5.6 %, w(0) 5.3 %, p(0) 2.7 % at most, l +3.9 % on average, "
        "K_I 0.988 K_eff, w(0) / sharp 0.949 (77 steps, 3 cut-backs); 100 cP: 4.5 %, 4.0 %, "
        "1.7 %, +3.7 %, 0.999, 0.950 (63 steps); 500 cP, h = ℓ = 5 mm: 4.8 %, 5.1 %, 3.3 %, "
        "+4.4 %, 1.007, 0.962 (63 steps); 0.06 cP below. The stiffer plane takes "
        "most of the error out of the viscous cracks' p(0) (4.1 → 2.7 %, 4.8 → 1.7 %) and up "
        "to a point out of their mean l (+4.8 → +3.9 %, +3.8 → +3.7 %), and shows the band's "
        "own stiffness at h = ℓ (w(0) / sharp 0.95 in every regime), but not out of the "
        "5 mm crack's l (+4.2 → +4.4 %): the viscous cracks' excess length is not mainly the "
        "domain's.\n")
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
    out.append(
        "**The viscous cracks' excess length (found: the flow at the tips).** The cracks grow "
        "at K_eff (the K_I "
        "column). On the demo's mesh the toughness-dominated crack is long too, once its rock "
        "is impermeable (below), but it is the band's stiffness there, which h = ℓ/2 takes "
        "out; the viscous cracks stay long at h = ℓ/2. Their excess falls slowly with ℓ (the "
        "mean errors above) and with Δt: the demo with "
        "Δt_max = 1 s and Δt₁ = 0.5 s instead of 2 s and 1 s (backward Euler) gave l / w(0) "
        "/ p(0) 5.2 / 4.9 / 3.6 % instead of 5.8 / 5.5 / 4.1 %, l 0.3–0.6 points closer over "
        "the whole run, and BDF2 (`time.scheme = \"bdf2\"`) on the demo's steps 5.1 / 5.0 / "
        "3.9 % (measured by hand, git 6940903): the time discretisation's share is about half a "
        "point. A candidate is the tip: the reference's net pressure drops to suction within "
        "the last per cent of l (the fluid must still reach the tip, where w → 0), and a band "
        "cannot carry that drop over its tip region, about 2ℓ. The reference's own pressure "
        "with its last ℓ (2ℓ) held at its value at l − ℓ (l − 2ℓ) gives K_I / K_eff = "
        f"{suction} (`tip_suction` in benchmarks/kgd.py, at each run's final t_eff): the "
        "suction the band misses grows with the viscosity and vanishes toward the K vertex. Read "
        "as a toughness deficit (−sensitivity × excess over ℓ), though, it would lengthen the "
        f"cracks by only {implied} (the table's order), less than the mean excess in every "
        "viscous run; if the tip is the cause, it acts through the flow (the fluid reaching "
        "the tip region at a higher pressure), which these numbers do not measure. Nor is it "
        "the band's discretisation across its width: with h = ℓ/2 at ℓ = 1 cm (500 cP, the "
        "old domain; by hand, git 37175ac) l 5.1 %, w(0) 5.4 %, p(0) 6.1 % at most, l +4.4 % on "
        "average (h = ℓ: 5.8 %, +4.8 %). In every run the computed opening is a nearly uniform "
        "fraction of the reference's at the same x/l, 0.945–0.96 of it on average from the "
        "inlet to 0.85 l (the final states of the 1 cm runs of the three fluids and of "
        "h = ℓ/2 at 500 cP): the crack has the reference's shape and volume, but is longer "
        "and thinner. It was the flow: the band's tip vertex kept an aperture (8 µm against "
        "56 µm at the well, 500 cP, h = ℓ = 1 cm), the fluid got through the last edge too "
        "easily and the tip's net pressure stayed at +0.45 MPa where the reference's falls to "
        "a suction. Since git a4d4fed the flow takes the aperture at the tips as 0 "
        "(hfcoupled/lubrication.py): the demo's run (1 rank, by hand) l 3.5 %, w(0) 4.0 %, "
        "p(0) 0.8 % at most, l +2.6 % on average (before: 5.6, 5.3, 2.7 %, +3.9 %), 63 steps "
        "without a cut-back; against a reference at K_eff with E' 5 % higher (the band's "
        "stiffness at h = ℓ) l +0.8 %, w(0) −1.9 %, p(0) −2.0 % on average. The water run "
        "does not change (its pressure is uniform). The table's runs predate it.\n")
    tough = [r for r in res["runs"] if r["regime"].startswith("toughness-dominated")]
    if tough:
        out.append(
            "**The toughness-dominated crack (open).** "
            + "; ".join(f"{r['name']}: l {100 * late_mean_error(r):+.1f} %, w(0) "
                        f"{100 * late_mean_error(r, *OPENING):+.1f} % "
                        f"on average, {int(sum(r['columns']['staggered_iterations']))} staggered "
                        f"iterations, {int(sum(r['columns']['cutbacks']))} cut-backs"
                        for r in tough)
            + ". **These rows predate git e95eb7e**: this case ran with the default "
            "leakoff.model = \"coupled\", and water leaks into the demo's 1e-20 m² matrix "
            "(λ_L = 2k/(μ b), 8300 times the 500 cP fluid's): at the end the fluid on Γ_h was "
            "0.911 (1 cm) and 0.880 (5 mm) of the injected, which is why the crack was short, "
            "and shorter with ℓ halved (b ∝ ℓ). The KGD references have no leak-off: "
            "case.benchmark = \"kgd\" now refuses the coupled model and the demo says "
            "leakoff.model = \"none\". Without the leak (by hand, git e95eb7e, the old domain) "
            "the 1 cm crack was long like the viscous ones: l 5.8 %, w(0) 6.1 %, p(0) 8.3 % at "
            "most, l +3.4 % on average, K_I 0.970 K_eff; on the 8 m × 16 m half plane "
            "(git a7adcd6): l 5.6 %, w(0) 5.4 %, p(0) 5.2 % at most, l +3.2 % on average, K_I "
            "1.005 K_eff, w(0) / sharp 0.950 (66 steps, 1 cut-back). At h = ℓ the band is "
            "stiffer than the crack it stands for "
            "(the w(0) / sharp column; its volume about 0.96 of the sharp crack's of its l and "
            "pressure in the larger plane), and a toughness-dominated crack lengthens with the "
            "stiffness, l ∝ E'^(2/3). With h = ℓ/2 (ℓ = 2 cm, h = 1 cm, the refinement 6 cm "
            "wide; 8 m × 16 m; by hand, git a7adcd6) the crack follows the K vertex on "
            "average: l +0.05 %, w(0) −1.6 %, p(0) +0.04 % over the second half, and at the end "
            "l +0.6 %, K_I 0.995 K_eff, its volume 0.997 of the sharp crack's; but its tip "
            "sticks: for 8 s at l = 0.32 m (t = 100–108 s) the pressure rose to +10.3 % and l "
            "fell 5.2 % behind, until the band broke through 2 cm (ℓ) in one step (cut back to "
            "0.5 s, 164 staggered iterations), so its largest errors, l 5.2 %, w(0) 3.7 %, "
            "p(0) 10.3 %, fail l 3 % and p(0) 5 % (70 steps, 1062 s on one core with another "
            "run alongside). Smaller sticks (t = 61–63, 71, 75 s) reached l −2.8 %, p(0) +9.1 %. "
            "The K vertex needs h ≤ ℓ/2 and a tip that does not stick; open.\n")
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
        "(a suction zone of 10–25 ℓ, p(0)/σ_c = 0.39–0.25). Carter leak-off has its own "
        "section below.\n")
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
        "records and set-up (rank 0's clocks). These runs predate git 62c1052, which put the "
        "demo on an 8 m × 16 m half plane (14.6k dofs): its 1-rank run there took 579 s with "
        "another run alongside, 77 steps, 2585 Newton and 1206 staggered iterations, the "
        "Newton solves 546 s of it (by hand from benchmarks/kgd.py's run, git a7adcd6); with "
        "the tips' aperture at 0 in the flow (git a4d4fed) 320 s with another run alongside, "
        "63 steps, 2411 Newton and 1054 staggered iterations, no cut-back (by hand, the same "
        "way).\n")
    out.append(table(["ranks", "dofs", "wall [s]", "steps", "Newton its", "staggered its",
                      "assembly", "aperture operator", "linear solve + rest of Newton",
                      "damage", "extraction", "other"], rows) + "\n")
    out.append(measured(res))
    return "\n".join(out)
