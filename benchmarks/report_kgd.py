"""Report sections of benchmarks/kgd.py (results/kgd.json), used by report.py."""

from __future__ import annotations

from kgd import fluid_and_mesh
from report import figure, measured, missing, pct, table

NAME = "kgd"
SECTION = "[KGD](#fracture-kgd-hydraulic-fractures-from-one-well)"
TITLE = "## Fracture: KGD — hydraulic fractures from one well\n"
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
                    + [" / ".join(pct(n[k], 0) for k, _ in QUANTITIES) if n else "–",
                       f"{lefm['K_I_over_K_eff']:.3f}", f"{lefm['inlet_opening_over_sharp']:.3f}",
                       f"{r['mass_balance_error_max']:.0e}", str(r["steps"]),
                       "yes" if r["passed"] else "**no**"])
    out.append(table(["fluid, mesh", "K_m (K_eff)", "regime", "l", "w(0)", "p(0)",
                      "nominal K_IC: l / w / p", "K_I / K_eff", "w(0) / sharp", "mass balance",
                      "steps", "passed"], rows) + "\n")
    out.append(
        "The last two columns check the final state against LEFM with its own pressure "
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
    resolutions = " → ".join(fluid_and_mesh(r["name"])[1] for r in next(iter(fluids.values())))
    out.append(
        "**Resolution.** From "
        f"{resolutions} (l/ℓ doubled; l / w(0) / p(0)): {pairs}. The inlet opening is "
        f"{1 - w_hi:.1%}–{1 - w_lo:.1%} below the sharp crack's of the same l and pressure "
        "(the last column), and the tip advances in bursts of a cell or two (stick-slip, "
        "largest for the toughness-dominated crack: the errors above are its peaks; the "
        "figure shows them). Measured by hand with this version's code (500 cP): over 40 s "
        "(l/ℓ ≤ 15) the errors were 7.3 / 8.4 / 6.8 % at h = ℓ = 1 cm and 5.6 / 6.8 / 6.8 % "
        "at h = ℓ/2 (K_I = 0.998 K_eff): at that l/ℓ halving h alone changes little, and no "
        "mesh met the tolerances, hence the demo's 120 s. w(0) and p(0) approach the "
        "reference as l/ℓ grows; the band's tip region (about 2ℓ) holds the fluid at the tip "
        "vertex's pressure where the reference's drops to suction within the last few per "
        "cent of l. l does less: the 500 cP crack stays 3–5 % long on both meshes, and it is "
        "that long (the energy it dissipated, over G_c,eff, is 0.303 m with ℓ = 5 mm, its "
        "measured l 0.297 m). Open; a candidate: the cracks leave the embedded line by a row "
        "of vertices (on the demo's mesh half of Γ_h's vertices, up to 1.6 cm off), and where "
        "Γ_h steps between rows its aperture dips (ℓ = 5 mm: 25 µm at a vertex between 42 "
        "and 35 µm), so that the fluid there fills less than the band opens.\n")
    out.append(
        "Not verified yet: the M vertex and the power-law M vertex. In the M vertex the inlet "
        "net pressure over the AT1 strength σ_c = sqrt(3 G_c E/(8ℓ)) is p(0)/σ_c = "
        "(2.3/K_m) sqrt(ℓ/l) (ν = 0.25; from the vertex solution, p(0) sqrt(l) = 0.43 K'/K_m), above 1 "
        "unless l/ℓ > (2.3/K_m)²: 30 at K_m = 0.42; and the injection into a thin initial "
        "crack raises it higher still. Two trials (K_IC = 0.5 MPa m^0.5, ℓ = h = 5 mm, σ_c = "
        "4.2 MPa; initial cracks of 0.05 m at 1 MPa and of 0.15 m at 0.75 MPa) reached 8.4 and "
        "5.0 MPa at the well in their first steps, and their staggered iterations did not "
        "converge at breakdown (max |Δd| 0.1 and 0.06 after 200 iterations). Carter leak-off "
        "has its own section below.\n")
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
        "records and set-up (rank 0's clocks).\n")
    out.append(table(["ranks", "dofs", "wall [s]", "steps", "Newton its", "staggered its",
                      "assembly", "aperture operator", "linear solve + rest of Newton",
                      "damage", "extraction", "other"], rows) + "\n")
    out.append(measured(res))
    return "\n".join(out)
