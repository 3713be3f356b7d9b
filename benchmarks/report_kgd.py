"""Report sections of benchmarks/kgd.py (results/kgd.json), used by report.py."""

from __future__ import annotations

from report import figure, measured, missing, pct, table

NAME = "kgd"
SECTION = "[KGD](#fracture-kgd-hydraulic-fractures-from-one-well)"
TITLE = "## Fracture: KGD — hydraulic fractures from one well\n"
QUANTITIES = (("half_length", "l"), ("inlet_opening", "w(0)"), ("inlet_net_pressure", "p(0)"))


def _met(check: dict) -> str:
    return "yes" if check["passed"] else "**no**"


def summary_rows(res) -> list[list[str]]:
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
    if res is None:
        return "\n".join(out) + missing(NAME)
    out.append(
        f"**Set-up.** `{res['case']}` (the demo, `make demo`): one wing of a plane-strain "
        "fracture (the well on the symmetry line x = 0, its rate Q0/2; Q0 = 2e-7 m²/s is the "
        "total), E' = 56 GPa, K_IC = 1.70 MPa m^0.5, dry impermeable rock, an initial crack of "
        "0.05 m holding fluid at 3 MPa, h = ℓ = 1 cm along the embedded crack line; the seed's "
        "three fluids (`fluid.viscosity`). **Reference:** the self-similar toughness–viscosity "
        "solution of K_m (`hfcoupled/analytical.py`), at the same fluid volume, with the "
        "phase-field crack's toughness on the mesh K_eff = K_IC sqrt(1 + 3h/(8ℓ)) (Bourdin, "
        "Francfort & Marigo 2008); errors are the largest over the second half of each run. "
        "l is Γ_h's extent along the crack line, continued to where d falls to d_c. "
        "**Tolerances** (issue #4): transition l 5 %, w(0) 10 %; K vertex (K_m ≥ 4) l 3 %, "
        "w(0) and p(0) 5 %.\n")
    rows = []
    for r in res["runs"]:
        e, n = r["max_relative_errors"], r.get("nominal_errors") or {}
        rows.append([r["name"], f"{r['K_m']:.2f} ({r['K_m_effective']:.2f})", r["regime"]]
                    + [pct(e[k], 1) for k, _ in QUANTITIES]
                    + [" / ".join(pct(n[k], 0) for k, _ in QUANTITIES) if n else "–",
                       f"{r['mass_balance_error_max']:.0e}", str(r["steps"]),
                       "yes" if r["passed"] else "**no**"])
    out.append(table(["fluid", "K_m (K_eff)", "regime", "l", "w(0)", "p(0)",
                      "nominal K_IC: l / w / p", "mass balance", "steps", "passed"], rows)
               + "\n")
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
        "phase-field crack on this mesh is tougher by sqrt(1 + 3h/(8ℓ)) = 1.17.\n")
    tough = max(res["runs"], key=lambda r: r["K_m"])
    if "tip" in tough:
        t = tough["tip"]
        k_eff = 1.70e6 * tough["toughness_factor"]
        out.append(
            f"**The toughness-dominated runs fail, and why.** The fluid now fills the fracture "
            f"to its tip: Γ_h's tips follow the damage to where d falls to d_c "
            f"(`fracture.tip_points`; before, Γ_h ended at its last vertex with d ≥ d_c, up "
            f"to an edge short of it, and the fluid left a dry zone there). In the "
            f"{tough['name']} run's final state, l = {t['half_length_m']:.4f} m and Γ_h "
            f"reaches {t['gamma_extent_m']:.4f} m; the stress intensity of the uniform net "
            f"pressure p(0) on the crack, p sqrt(π l), is {t['K_wet_tip'] / 1e6:.3f} MPa m^0.5 "
            f"against K_eff = {k_eff / 1e6:.3f}: the crack grows at a toughness about "
            f"{t['K_wet_tip'] / k_eff - 1:.0%} above the phase-field's K_eff, so its pressure "
            "is too high and it is too short. The excess shrinks with ℓ: at ℓ = h = 2.5 mm "
            "(l/ℓ ≈ 40) p(0) was 24 % above the reference at t = 19 s against 40 % at "
            "ℓ = 1 cm (measured by hand, git 6426ba8). It is not the band's width (across the "
            "grown band the AT1 crack-length functional per unit length is 1.38, the mesh "
            "factor 1 + 3h/(8ℓ) = 1.375), nor the split (`damage.split = spectral`: the "
            "initial crack held 6.9 MPa without growing). It is the pressure's work on the "
            "band's cap ahead of the tip, which the face load to Γ_h's end vertex leaves out "
            "(next paragraph).\n")
    out.append(
        "**The band's caps: `fracture.tip_load = \"caps\"`.** In the variational "
        "formulation (Bourdin, Chukwudozie & Yoshioka 2012) the opening volume −∫ u·∇d and "
        "the pressure's work count the band's cap ahead of a tip too; the Griffith benchmark's "
        "crack, loaded so, breaks down within 3 % of LEFM. With `caps` the tip vertex's "
        "shares take the cap: its opening volume is stored fluid and the pressure works on it "
        "(the load is the work conjugate of the stored volume, so the staggering converges; "
        "the flow's aperture stays without the cap). Measured by hand with the code "
        "of this table on its cases (1 rank, backward Euler, Δt ≤ 2 s), largest errors over the "
        "second half, l / w(0) / p(0):\n\n"
        "| fluid | faces (the default) | caps |\n|---|---|---|\n"
        "| 500 cP | 3.6 / 4.5 / 2.9 % | 7.3 / 8.4 / 6.8 % |\n"
        "| 100 cP | 6.1 / 10.3 / 24.6 % | 6.3 / 7.5 / 7.4 % |\n"
        "| 0.06 cP | 14.4 / 11.1 / 37.2 % | 5.1 / 7.2 / 9.8 % |\n\n"
        "With caps the water crack grows at K_eff (p(0) within 3 % but in one stick phase, "
        "+9.8 %), but the viscous cracks run 5–7 % long with w(0) 7–8 % low: the cap is "
        "loaded with the tip vertex's pressure, and the near-tip pressure drop of a viscous "
        "crack (down to suction within the tip region) is not resolved by the P1 pressure on "
        "an h = ℓ = 1 cm Γ_h. That error depends on the step: the 500 cP crack with caps is "
        "6.5 % long at Δt ≤ 2 s, 3–6 % (stick-slip of the one-cell growth) at Δt ≤ 0.5 s with "
        "backward Euler, and 4–6 % with BDF2 at Δt ≤ 2 or 1 s; at ℓ = h = 5 mm (Δt ≤ 2 s) "
        "5.7 %. So `faces` stays the default, and `caps` is the choice for "
        "toughness-dominated growth.\n")
    out.append(
        "**Fixed: the fluid's start-of-step volumes on a Γ_h rebuilt within the step.** "
        "When the crack grew within a step, the fluid of the step's start was shared out "
        "along the new Γ_h as the current iterate's opening, i.e. as at the step's end: the "
        "step's new opening at the tips was filled without a flow there. Now it is shared as "
        "the opening of the step's start state. Its effect here is small (500 cP: l / w(0) / "
        "p(0) from 4.1 / 5.8 / 4.2 % to 3.6 / 4.5 / 2.9 %; the final l unchanged to 3 "
        "digits). What remains: the cracks' growth depends too little on the viscosity. At "
        "t = 40 s the 500 cP and 0.06 cP cracks reach l = 0.147 and 0.153 m against 0.144 "
        "and 0.172 m in the references (with caps 0.152 and 0.173 m): with faces the "
        "excess toughness holds the water crack back, with caps the viscous crack is not "
        "held back enough.\n")
    out.append(
        "Not yet verified here: the M vertex (K_m ≤ 0.5: its net pressure near the well exceeds "
        "the AT1 strength unless l/ℓ ≳ 100), the power-law and Carter leak-off cases.\n")
    out.append(measured(res))
    return "\n".join(out)


def performance_section(res) -> str:
    out = ["## KGD demo: run time and cost split\n"]
    if res is None:
        return "\n".join(out) + missing(NAME)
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
